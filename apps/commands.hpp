// The subcommands of the cablekit tool, one adder per source file. Each adds its subcommands to
// `app` with callbacks that run the command and store its exit code in `rc`.
#pragma once

#include <CLI/CLI.hpp>

namespace cablekit::cli {

/// robots, show (cmd_robots.cpp).
void addRobotCommands(CLI::App& app, int& rc);
/// ik, fk, analyze (cmd_kinematics.cpp).
void addKinematicsCommands(CLI::App& app, int& rc);
/// tensions, indices (cmd_statics.cpp).
void addStaticsCommands(CLI::App& app, int& rc);
/// workspace, compare (cmd_workspace.cpp).
void addWorkspaceCommands(CLI::App& app, int& rc);
/// design adaptive (cmd_design.cpp).
void addDesignCommands(CLI::App& app, int& rc);
/// exercise list, show, sample (cmd_exercise.cpp).
void addExerciseCommands(CLI::App& app, int& rc);
/// simulate (cmd_simulate.cpp).
void addSimulateCommands(CLI::App& app, int& rc);
/// run (cmd_run.cpp).
void addRunCommands(CLI::App& app, int& rc);
/// import caspr, import wirex (cmd_import.cpp).
void addImportCommands(CLI::App& app, int& rc);
/// draw (cmd_draw.cpp).
void addDrawCommands(CLI::App& app, int& rc);
/// vision locate, render, calibrate, boards, sweep (cmd_vision.cpp).
void addVisionCommands(CLI::App& app, int& rc);
/// log list, show, export (cmd_log.cpp).
void addLogCommands(CLI::App& app, int& rc);
/// autotune (cmd_autotune.cpp).
void addAutotuneCommands(CLI::App& app, int& rc);
/// serve: the therapist console's server (docs/console.md).
void addServeCommands(CLI::App& app, int& rc);

}  // namespace cablekit::cli
