#pragma once
// The view's wire format to the page: compact JSON written by hand (a frame of 500 agents
// is encoded 20 times a second; positional arrays instead of keyed objects keep it near
// 45 bytes an agent). docs/processes.md ("The view") documents the fields; the page
// (view_page.cpp) is their only reader.
//
//   init:  {"mode":"live"|"replay","scenario":..,"model":"2d"|"3d","n":N,"dt":..,
//           "duration":..,"lockstep":bool,"sensor":null|{"gamma","l_min","l_max","mount"},
//           "history_period":..,"hist":[row..],"epoch":e,"slots":[[d,alpha],..]}: the
//           epoch in force and its slots; a replay's also "frames":K,"t_first","t_last"
//           (its frame count and first and last run time)
//   frame: {"tick":k,"t":..,"wall":..,"epoch":e,"formation":"..",["slots":[[d,alpha],..],]
//           "leader":null|[vl1x,vl1y,vl2x,vl2y,Theta_B,psi,v_VS,psi'],
//           "agents":[null|[x,y,theta,pos_err,flags],..],"hist":[row..]}
//          flags: 1 alive, 2 detected; "slots" only when asked for (live: when the
//          epoch changes, the page keeps them)
//   row:   [index,t,x1,y1,e1,x2,y2,e2,..] (null for an agent not heard yet)
//
// Positions and headings carry 7 decimals (the page's state equals the recording to
// 1e-7), pos_err 4 significant digits; history rows 3 decimals and 3 digits (they only
// draw trails and sparklines).

#include <optional>
#include <string>
#include <vector>

#include "coordinator/view/view_model.h"

namespace swarm::view {

/// A replay's extent: its frame count and first and last run time.
struct ReplayRange {
  std::size_t frames = 0;
  double t_first = 0.0;
  double t_last = 0.0;
};

/// An epoch and its slots.
struct FormationOf {
  std::uint32_t epoch = 0;
  std::vector<Slot> slots;
};

/// `replay`: given for a replay, none live; `formation`: the one in force.
std::string EncodeInit(const ViewSetup& setup, const std::vector<HistoryRow>& history,
                       const std::optional<ReplayRange>& replay = std::nullopt,
                       const FormationOf& formation = {});
std::string EncodeFrame(const ViewFrame& frame, const std::vector<HistoryRow>& history,
                        bool with_slots);

/// A JSON string literal of `text` (quotes, backslashes and control characters escaped;
/// bytes >= 0x80 passed through, so valid UTF-8 stays valid).
std::string JsonString(const std::string& text);

}  // namespace swarm::view
