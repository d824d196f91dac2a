#include "coordinator/process/plan_surveillance.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "config/scenario/config_error.h"
#include "config/scenario/scalar_text.h"
#include "config/scenario/scenario_loader.h"
#include "coordinator/plan/surveillance_planner.h"
#include "sim/runner/surveillance_flight.h"

namespace swarm {
namespace {

// printf into a stream (the report's columns are printf formats).
__attribute__((format(printf, 2, 3))) void Print(std::ostream& os, const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string text(static_cast<std::size_t>(std::max(n, 0)) + 1, '\0');
  std::vsnprintf(text.data(), text.size(), format, args);
  va_end(args);
  text.resize(static_cast<std::size_t>(std::max(n, 0)));
  os << text;
}

// A whole-string double, or a message naming the option and the text.
// A number, or with `angle` an angle ("pi/2", "0.25pi"), read by the scenario files' rules
// (config/scenario/scalar_text.h), so `--gamma pi/2` means what `gamma: pi/2` does.
std::optional<std::string> ParseNumberArg(const std::string& option, const std::string& text,
                                          double& out, bool angle) {
  const bool parsed = angle ? ParseAngleText(text, &out) : ParseDoubleText(text, &out);
  if (!parsed) {
    return option + " = '" + text + "': must be " +
           (angle ? "an angle (a number or k*pi/m, e.g. pi/2)" : "a number");
  }
  return std::nullopt;
}

// Maps a ValidateSurveillanceInputs key to the option that sets it.
std::string OptionOfInputKey(const std::string& key) {
  static const std::map<std::string, std::string> options = {
      {"v_min", "--vmin"},  {"v_max", "--vmax"},  {"gamma", "--gamma"},   {"v_target", "--vt"},
      {"l_min", "--range"}, {"l_max", "--range"}, {"radius", "--radius"}, {"alpha_1", "--alpha1"}};
  const auto it = options.find(key);
  return it == options.end() ? key : it->second;
}

nlohmann::json PlanJson(const SurveillancePlan& p) {
  nlohmann::json j = {{"n_star", p.n_star},
                      {"n_naive", p.n_naive},
                      {"delta_alpha", p.delta_alpha},
                      {"slot_angles", p.slot_angles},
                      {"radius", p.radius},
                      {"theta_rate_min", p.theta_rate_min},
                      {"theta_rate_max", p.theta_rate_max},
                      {"design_v_target", p.design_v_target},
                      {"design_w", p.design_w},
                      {"explanation", p.explanation}};
  // JSON has no NaN: an undefined quotient or angle is null.
  j["n_star_quotient"] =
      std::isfinite(p.n_star_quotient) ? nlohmann::json(p.n_star_quotient) : nlohmann::json();
  j["max_separation_angle"] = std::isfinite(p.max_separation_angle)
                                  ? nlohmann::json(p.max_separation_angle)
                                  : nlohmann::json();
  return j;
}

void PrintPlan(std::ostream& out, const SurveillanceInputs& in, const SurveillancePlan& p) {
  Print(out, "case          %s\n", SurveillanceCaseName(p.surveillance_case));
  Print(out, "inputs        V_min %g m/s, V_max %g m/s, gamma %.6g rad, v_t %g m/s, L %g..%g m\n",
        in.v_min, in.v_max, in.gamma, in.v_target, in.l_min, in.l_max);
  if (std::isfinite(p.n_star_quotient)) {
    Print(out, "N*            %d  (ceil(%.9g); naive ceil(2 pi/gamma) = %d)\n", p.n_star,
          p.n_star_quotient, p.n_naive);
  } else {
    Print(out, "N*            %d  (gamma/2 >= max|beta| = %.6g rad)\n", p.n_star,
          p.max_separation_angle);
  }
  Print(out, "delta_alpha   %.6f rad (%.4g deg)%s\n", p.delta_alpha, p.delta_alpha * 180.0 / kPi,
        p.surveillance_case == SurveillanceCase::kCaseII ? ", half circle" : "");
  Print(out, "radius d      %g m\n", p.radius);
  Print(out, "Theta'        [%.6g, %.6g] rad/s  (Theta' d in [%.6g, %.6g] m/s)\n", p.theta_rate_min,
        p.theta_rate_max, p.theta_rate_min * p.radius, p.theta_rate_max * p.radius);
  Print(out, "slots         i  alpha [rad]  alpha [deg]\n");
  for (std::size_t i = 0; i < p.slot_angles.size(); ++i) {
    Print(out, "              %-2zu %11.6f  %11.4f\n", i + 1, p.slot_angles[i],
          p.slot_angles[i] * 180.0 / kPi);
  }
  Print(out, "why           %s\n", p.explanation.c_str());
}

nlohmann::json VerificationJson(const CoverageVerification& v) {
  return {{"n_at_target_speed", v.n_at_target_speed},
          {"hardest_theta_rate", v.hardest_theta_rate},
          {"n_case_wide", v.n_case_wide},
          {"hardest_case_v_target", v.hardest_case_v_target},
          {"hardest_case_w", v.hardest_case_w},
          {"plan_worst_coverage", v.plan_worst_coverage},
          {"plan_worst_gap_rad", v.plan_worst_gap_rad}};
}

void PrintVerification(std::ostream& out, const SurveillanceInputs& in, const SurveillancePlan& p,
                       const CoverageVerification& v, const CoverageSearchOptions& o) {
  auto n_text = [&](int n) {
    return n == 0 ? "none up to " + std::to_string(o.max_agents) : std::to_string(n);
  };
  Print(out,
        "verify        smallest N with coverage 1 (uniform %s spacing, every phase exact, Theta' "
        "at %d points)\n",
        p.surveillance_case == SurveillanceCase::kCaseII ? "pi/N" : "2 pi/N", o.rate_samples);
  Print(out, "  at v_t = %g over Theta' in [%.6g, %.6g]:  N = %s  (hardest Theta' = %.6g rad/s)\n",
        in.v_target, p.theta_rate_min, p.theta_rate_max, n_text(v.n_at_target_speed).c_str(),
        v.hardest_theta_rate);
  Print(out,
        "  over every (v_t, Theta' d) of case %s:     N = %s  (hardest v_t = %.6g, Theta' d "
        "= %.6g)\n",
        SurveillanceCaseName(p.surveillance_case), n_text(v.n_case_wide).c_str(),
        v.hardest_case_v_target, v.hardest_case_w);
  Print(out, "  paper N*:                                 N = %d\n", p.n_star);
  Print(out, "  the plan's %d slots at v_t: worst coverage %.6g, longest gap %.6g rad\n", p.n_star,
        v.plan_worst_coverage, v.plan_worst_gap_rad);
}

nlohmann::json BandAdviceJson(const BandAdvice& a) {
  nlohmann::json j = {{"theta_rate_cap", a.theta_rate_cap}, {"options", nlohmann::json::array()}};
  j["best_min_speed"] =
      std::isfinite(a.best_min_speed) ? nlohmann::json(a.best_min_speed) : nlohmann::json();
  for (const BandOption& o : a.options) {
    j["options"].push_back({{"n", o.n},
                            {"spacing", o.half_circle ? "pi/n" : "2pi/n"},
                            {"theta_rate", o.theta_rate},
                            {"coverage", o.coverage},
                            {"on_slot_fraction", o.on_slot_fraction},
                            {"longest_gap_rad", o.longest_gap_rad},
                            {"longest_gap_s", o.longest_gap_s}});
  }
  return j;
}

// The band flown: what the flights were, for the report.
struct BandFlightReport {
  FlownBandAdvice advice;
  FlownBandSearch search;
  std::string target;  ///< how the target moved, in words
  double dt = 0.0;
  double duration = 0.0;
  double seconds = 0.0;  ///< wall time of the search
};

// "on a straight line" or "turning at omega_t = ..." for the flights' target.
std::string TargetMotionText(const Sinusoid& turn_rate) {
  if (turn_rate.offset == 0.0 && turn_rate.amplitude == 0.0) return "on a straight line";
  char text[160];
  std::string omega;
  if (turn_rate.offset != 0.0) {
    std::snprintf(text, sizeof text, "%g", turn_rate.offset);
    omega = text;
  }
  if (turn_rate.amplitude != 0.0) {
    std::snprintf(text, sizeof text, "%s%g sin(%g t", omega.empty() ? "" : " + ",
                  turn_rate.amplitude, turn_rate.frequency);
    omega += text;
    if (turn_rate.phase != 0.0) {
      std::snprintf(text, sizeof text, " + %g", turn_rate.phase);
      omega += text;
    }
    omega += ")";
  }
  return "turning at omega_t = " + omega + " rad/s";
}

nlohmann::json FlownBandAdviceJson(const BandFlightReport& r) {
  const FlownBandAdvice& a = r.advice;
  nlohmann::json j = {{"theta_rate_cap", a.theta_rate_cap},
                      {"coverage_goal", a.coverage_goal},
                      {"flights", a.flights},
                      {"rate_samples", r.search.rate_samples},
                      {"max_agents", r.search.max_agents},
                      {"target", r.target},
                      {"dt", r.dt},
                      {"duration", r.duration},
                      {"seconds", r.seconds},
                      {"options", nlohmann::json::array()}};
  j["n_for_goal"] = a.n_for_goal > 0 ? nlohmann::json(a.n_for_goal) : nlohmann::json();
  for (const FlownBandOption& o : a.options) {
    j["options"].push_back({{"n", o.formation.n},
                            {"spacing", o.formation.half_circle ? "pi/n" : "2pi/n"},
                            {"theta_rate", o.formation.theta_rate},
                            {"coverage", o.flown.coverage},
                            {"longest_gap_s", o.flown.longest_gap_s},
                            {"min_speed", o.flown.min_speed},
                            {"max_speed", o.flown.max_speed},
                            {"speed_breach_ticks", o.flown.speed_breach_ticks},
                            {"kinematic_coverage", o.kinematic_coverage}});
  }
  return j;
}

void PrintBandAdvice(std::ostream& out, const SurveillanceInputs& in, const BandAdvice& a,
                     const std::optional<BandFlightReport>& flown) {
  if (a.options.empty() || !flown) {
    Print(out, "no rigid circle helps: every Theta' asks some slot for more than V_max\n");
    return;
  }
  const FlownBandAdvice& f = flown->advice;
  Print(out,
        "what can be done: |Theta'| <= (V_max - v_t)/d = %.6g rad/s keeps every speed <= V_max,\n"
        "  but at every such Theta' some slot is slower than V_min = %g (at best %.6g m/s): a\n"
        "  UAV cannot sit on it, and its control law takes it off the slot and back.\n"
        "  Flown in process with the agents' control law for %g s at dt %g, the\n"
        "  target %s;\n"
        "  per N the best of Theta' = cap k/%d (k = 1..%d) on both spacings (%d flights,\n"
        "  %.1f s). 'rejoin at once' is the kinematic estimate of the same circle:\n",
        a.theta_rate_cap, in.v_min, a.best_min_speed, flown->duration, flown->dt,
        flown->target.c_str(), flown->search.rate_samples, flown->search.rate_samples, f.flights,
        flown->seconds);
  Print(out, "   N  spacing  Theta' [rad/s]  coverage  longest gap [s]  rejoin at once\n");
  for (const FlownBandOption& o : f.options) {
    Print(out, "  %2d  %-7s  %14.6g  %8.4f  %15.2f  %14.4f\n", o.formation.n,
          o.formation.half_circle ? "pi/N" : "2pi/N", o.formation.theta_rate, o.flown.coverage,
          o.flown.longest_gap_s, o.kinematic_coverage);
  }
  if (f.n_for_goal > 0) {
    const FlownBandOption& o = f.options.back();
    Print(out, "  the smallest N covering >= %g as flown: %d (%.4f at Theta' = %.6g, %s spacing)\n",
          f.coverage_goal, f.n_for_goal, o.flown.coverage, o.formation.theta_rate,
          o.formation.half_circle ? "pi/N" : "2pi/N");
  } else {
    Print(out, "  no N up to %d reaches coverage %g as flown\n", flown->search.max_agents,
          f.coverage_goal);
  }
}

}  // namespace

int PlanSurveillanceCommand(const PlanSurveillanceArgs& args, std::ostream& out,
                            std::ostream& err) {
  const char* me = "swarm-coordinator plan-surveillance";
  SurveillanceInputs in;
  std::vector<std::string> errors;
  std::vector<std::string> unparsed;  // options whose text was no number: not validated
  auto number = [&](const std::string& option, const std::string& text, double& value,
                    bool required, bool angle = false) {
    if (text.empty() && required) {
      errors.push_back(option + " is required");
      unparsed.push_back(option.substr(0, option.find(' ')));
    } else if (!text.empty()) {
      if (auto why = ParseNumberArg(option, text, value, angle)) {
        errors.push_back(*why);
        unparsed.push_back(option.substr(0, option.find(' ')));
      }
    }
  };
  double coverage_goal = FlownBandSearch{}.coverage_goal;
  if (!args.coverage_goal.empty()) {
    number("--coverage-goal", args.coverage_goal, coverage_goal, false);
    if (unparsed.empty() && !(coverage_goal > 0.0 && coverage_goal <= 1.0)) {
      errors.push_back("--coverage-goal = " + args.coverage_goal + ": must be in (0, 1]");
    }
  }
  // With a scenario file the inputs are its surveillance section, and the band is flown
  // as the file flies it.
  std::optional<Scenario> scenario;
  if (!args.scenario.empty()) {
    std::vector<std::string> given;
    for (const auto& [option, text] :
         {std::pair<const char*, const std::string&>{"--vmin", args.v_min},
          {"--vmax", args.v_max},
          {"--gamma", args.gamma},
          {"--vt", args.v_target},
          {"--range", args.range},
          {"--radius", args.radius},
          {"--alpha1", args.alpha_1}}) {
      if (!text.empty()) given.push_back(option);
    }
    for (const std::string& option : given) {
      errors.push_back(option + ": not with --scenario (the file's surveillance section gives it)");
    }
    if (given.empty()) {
      try {
        scenario = LoadScenarioFile(args.scenario);
      } catch (const ConfigError& e) {
        for (const auto& m : e.messages()) errors.push_back("--scenario: " + m);
      } catch (const std::exception& e) {
        errors.push_back("--scenario " + args.scenario + ": " + e.what());
      }
      if (scenario && !scenario->surveillance.enabled) {
        errors.push_back("--scenario " + args.scenario +
                         ": not a surveillance scenario (no surveillance section)");
        scenario.reset();
      }
    }
    if (!errors.empty()) {
      for (const auto& e : errors) Print(err, "%s: %s\n", me, e.c_str());
      return 2;
    }
    in = SurveillanceInputsOf(scenario->surveillance);
  } else {
    number("--vmin", args.v_min, in.v_min, true);
    number("--vmax", args.v_max, in.v_max, true);
    number("--gamma", args.gamma, in.gamma, true, true);
    number("--vt", args.v_target, in.v_target, true);
  }
  if (!args.range.empty()) {
    const auto colon = args.range.find(':');
    if (colon == std::string::npos || args.range.find(':', colon + 1) != std::string::npos) {
      errors.push_back("--range = '" + args.range + "': must be L_min:L_max, e.g. 8:12");
      unparsed.push_back("--range");
    } else {
      number("--range (L_min)", args.range.substr(0, colon), in.l_min, true);
      number("--range (L_max)", args.range.substr(colon + 1), in.l_max, true);
    }
  }
  if (!args.radius.empty()) {
    double d = 0.0;
    number("--radius", args.radius, d, false);
    in.radius = d;
  }
  if (!args.alpha_1.empty()) {
    double a = 0.0;
    number("--alpha1", args.alpha_1, a, false, true);
    in.alpha_1 = a;
  }
  for (std::string m : ValidateSurveillanceInputs(in, "")) {
    m.erase(0, 1);  // the '.' after the empty prefix
    const std::string option = OptionOfInputKey(m.substr(0, m.find(' ')));
    if (std::find(unparsed.begin(), unparsed.end(), option) == unparsed.end()) {
      errors.push_back(option + ": " + m);
    }
  }
  if (!errors.empty()) {
    for (const auto& e : errors) Print(err, "%s: %s\n", me, e.c_str());
    return 2;
  }

  const SurveillancePlanResult result = PlanSurveillance(in);
  nlohmann::json j = {{"case", SurveillanceCaseName(result.surveillance_case)},
                      {"inputs",
                       {{"v_min", in.v_min},
                        {"v_max", in.v_max},
                        {"gamma", in.gamma},
                        {"v_target", in.v_target},
                        {"l_min", in.l_min},
                        {"l_max", in.l_max}}}};
  if (!result.plan) {
    const BandAdvice advice = AdviseBand(in);
    j["error"] = result.error;
    j["remedies"] = result.remedies;
    j["band_advice"] = BandAdviceJson(advice);
    // The band as flown (math.md section 6.7): every candidate formation run in process.
    std::optional<BandFlightReport> flown;
    if (!advice.options.empty()) {
      const Scenario base = scenario ? *scenario : SurveillanceScenarioOf(in);
      flown.emplace();
      flown->search.coverage_goal = coverage_goal;
      flown->target = TargetMotionText(base.surveillance.target.turn_rate);
      if (scenario) flown->target += " as " + args.scenario + " flies it";
      flown->dt = base.dt;
      flown->duration = base.duration;
      const auto start = std::chrono::steady_clock::now();
      flown->advice = AdviseBandAsFlown(in, BandFlightOver(base), flown->search);
      flown->seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      j["band_advice_flown"] = FlownBandAdviceJson(*flown);
    }
    Print(err, "%s: no plan (case %s): %s\n", me, SurveillanceCaseName(result.surveillance_case),
          result.error.c_str());
    for (const auto& r : result.remedies) Print(err, "  feasible if you %s\n", r.c_str());
    if (args.json) {
      out << j.dump(2) << "\n";
    } else {
      PrintBandAdvice(out, in, advice, flown);
    }
    return 1;
  }
  const SurveillancePlan& plan = *result.plan;
  j["plan"] = PlanJson(plan);
  const CoverageSearchOptions search;
  std::optional<CoverageVerification> verification;
  if (args.verify) {
    verification = VerifySurveillancePlan(in, plan, search);
    j["verify"] = VerificationJson(*verification);
  }
  if (args.json) {
    out << j.dump(2) << "\n";
  } else {
    PrintPlan(out, in, plan);
    if (verification) PrintVerification(out, in, plan, *verification, search);
  }
  return 0;
}

}  // namespace swarm
