#include "coordinator/process/plan_surveillance.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "config/scenario/scalar_text.h"
#include "coordinator/plan/surveillance_planner.h"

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

void PrintBandAdvice(std::ostream& out, const SurveillanceInputs& in, const BandAdvice& a) {
  if (a.options.empty()) {
    Print(out, "no rigid circle helps: every Theta' asks some slot for more than V_max\n");
    return;
  }
  Print(out,
        "what can be done: |Theta'| <= (V_max - v_t)/d = %.6g rad/s keeps every speed <= V_max,\n"
        "  but at every such Theta' some slot is slower than V_min = %g (at best %.6g m/s).\n"
        "  Letting a UAV weave about its slot (counted blind) while the slot is too slow, the\n"
        "  best constant Theta' per N covers:\n",
        a.theta_rate_cap, in.v_min, a.best_min_speed);
  Print(out,
        "   N  spacing  Theta' [rad/s]  coverage  longest gap [rad]  [s, straight target]  "
        "on slot\n");
  for (const BandOption& o : a.options) {
    Print(out, "  %2d  %-7s  %14.6g  %8.4f  %17.4f  %20.3f  %7.3f\n", o.n,
          o.half_circle ? "pi/N" : "2pi/N", o.theta_rate, o.coverage, o.longest_gap_rad,
          o.longest_gap_s, o.on_slot_fraction);
    if (o.coverage >= 1.0) {
      Print(out, "  (coverage 1 from N = %d on; --json lists every N)\n", o.n);
      break;
    }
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
  number("--vmin", args.v_min, in.v_min, true);
  number("--vmax", args.v_max, in.v_max, true);
  number("--gamma", args.gamma, in.gamma, true, true);
  number("--vt", args.v_target, in.v_target, true);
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
    Print(err, "%s: no plan (case %s): %s\n", me, SurveillanceCaseName(result.surveillance_case),
          result.error.c_str());
    for (const auto& r : result.remedies) Print(err, "  feasible if you %s\n", r.c_str());
    if (args.json) {
      out << j.dump(2) << "\n";
    } else {
      PrintBandAdvice(out, in, advice);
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
