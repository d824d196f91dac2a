#pragma once
// The view's web page: one self-contained HTML file (no external scripts, styles or fonts:
// the machines it runs on have no internet), canvas 2D drawing in plain JavaScript. It
// reads the formats of view_json.h: live from the server-sent events of /events, a replay
// from /api/replay/init and /api/replay/frame?i=K. `window.swarmView.state()` returns what
// it shows ({mode, t, tick, epoch, formation, frames, agents: [{id, x, y, theta, pos_err,
// alive}]}) for tests and scripts, `window.swarmView.screen(id)` where agent id is drawn.

#include <string_view>

namespace swarm::view {

std::string_view ViewPageHtml();

}  // namespace swarm::view
