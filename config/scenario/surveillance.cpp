#include "config/scenario/surveillance.h"

#include <algorithm>
#include <limits>

namespace swarm {

VirtualStructureParams SurveillanceLeaderParams(const SurveillanceSetup& s) {
  VirtualStructureParams p;
  p.vl2_distance = s.radius;
  p.path_rate = s.target.turn_rate;
  p.speed_rate = Sinusoid::Constant(0.0);
  p.frame_mode = FrameMode::kRate;
  p.frame_rate = Sinusoid::Constant(s.frame_rate);
  return p;
}

SurveillanceInputs SurveillanceInputsOf(const SurveillanceSetup& s) {
  SurveillanceInputs in;
  in.v_min = s.v_min;
  in.v_max = s.v_max;
  in.gamma = s.sensor.gamma;
  in.v_target = s.target.speed;
  in.l_min = s.sensor.l_min;
  in.l_max = s.sensor.l_max;
  in.radius = s.radius;
  in.alpha_1 = s.alpha_1;
  return in;
}

VirtualStructureState SurveillanceLeaderStart(const SurveillanceSetup& s, double frame_angle) {
  VirtualStructureState v;
  v.position = s.target.position;
  v.path_heading = s.target.heading;
  v.speed = s.target.speed;
  v.frame_angle = frame_angle;
  return v;
}

}  // namespace swarm
