// Drawings of a robot (cablekit draw) and animations of a run (cablekit simulate --animate), drawn
// by gnuplot: frame, exits and pulleys, blocks and guides, cables, platform and attachments.
#pragma once

#include <string>
#include <vector>

#include "cablekit/model/robot_model.hpp"
#include "cablekit/session/record.hpp"

namespace cablekit::cli {

/// The robot at one instant.
struct RobotState {
  double t = 0;          ///< Time (s), shown in an animation's title.
  Pose pose;             ///< Platform pose.
  BlockVector blocks;    ///< Block coordinates (one per block).
  CableVector tensions;  ///< Cable tensions (N); empty: the cables are not coloured.
};

/// Writes `stem`.png and `stem`.svg: the robot in state s, in x-y for a planar robot, as a 3-D
/// view and the three projections for a spatial one. Throws cablekit::Error when the pose is not
/// reachable or gnuplot fails.
void drawRobot(const RobotModel& model, const RobotState& s, const std::string& title,
               const std::string& stem);

/// Frames of an animation and the time between them.
struct Animation {
  std::vector<RobotState> frames;
  int delay_cs = 4;  ///< Time between frames (1/100 s), the frames' spacing in simulated time.
};

/// The record's simulated poses, blocks and tensions at most `fps` frames per second and at most
/// `max_frames` frames in all (a longer run gets a lower rate), so that it plays in real time.
Animation recordAnimation(const RobotModel& model, const SessionRecord& rec, double fps = 25,
                          int max_frames = 250);

/// Writes `stem`.gif: the frames as an animated GIF (gnuplot's gif terminal), on fixed axes.
/// Throws cablekit::Error when there is no frame, a pose is not reachable or gnuplot fails.
void animateRobot(const RobotModel& model, const Animation& a, const std::string& title,
                  const std::string& stem);

}  // namespace cablekit::cli
