#pragma once
// The draws of a family's optional blocks (scenario_family.hpp), private to
// vine::experiments: the generator calls them in this order on the family's own stream.
#include <string>
#include <utility>
#include <vector>

#include "scenario_draw.hpp"
#include "vine/experiments/scenario_family.hpp"

namespace vine::experiments {

/// The model robot (and the physics that goes with its size) drawn into s.robot, s.physics.
void drawModelRobot(Draw& draw, const ModelRobotDraw& options, sim::Scenario& s, FamilyClasses& classes);

/// The tip camera drawn into s.camera, and with options.draws_effects what it does to the
/// image into s.camera_effects.
void drawCamera(Draw& draw, const CameraDraw& options, sim::Scenario& s, FamilyClasses& classes);

/// Noise, lighting and base pose drawn into s; the factor on the target lights' intensity.
double drawRoom(Draw& draw, const RoomDraw& options, sim::Scenario& s, FamilyClasses& classes);

/// Clutter placed around the drawn targets (g.scenario.targets and g.targets set).
void drawClutter(Draw& draw, const ClutterDraw& options, GeneratedScenario& g, FamilyClasses& classes);

/// The largest angle off the camera axis [deg] that is in view in every direction (the
/// inscribed circle of the image), for placing targets a camera sees when they are designated.
double inViewHalfAngleDeg(const KannalaBrandtCamera& camera);

}  // namespace vine::experiments
