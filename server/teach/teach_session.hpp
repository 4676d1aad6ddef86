#pragma once

#include <cstdint>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/controller/command.hpp"
#include "control/controller/controller_config.hpp"
#include "control/controller/params.hpp"
#include "control/controller/trajectory/path_planner.hpp"
#include "control/kinematics/geometry.hpp"
#include "control/rt/state_snapshot.hpp"
#include "server/api/api_backend.hpp"
#include "server/api/command_parser.hpp"
#include "server/api/messages.hpp"
#include "server/store/program.hpp"
#include "server/teach/program_repository.hpp"

namespace krhr::server {

// The answer to a teach command: an ack with `extra` fields, or an error.
struct TeachReply {
  bool ok = true;
  ErrorReply error;
  nlohmann::json extra = nlohmann::json::object();
};
using TeachDone = std::function<void(const TeachReply&)>;

// What the teach session needs from the station and the server.
struct TeachDeps {
  kin::Geometry geometry;
  controller::ControllerConfig controller;  // joint limits, workspace box
  std::function<rt::StateSnapshot()> state;
  std::function<controller::ParamSet()> params;
  // Pushes a checked path towards the control thread (false: the hand-off is full).
  std::function<bool(const trajectory::PlannedPath&)> push_path;
  std::function<void(controller::Command, CommandDone)> submit;
  // Sends a message to every client (the program after each change).
  std::function<void(const std::string&)> broadcast;
  ProgramRepository* programs = nullptr;  // null: save/load refused
};

// The program being taught, and the commands that edit, store and play it (DESIGN.md 5):
// waypoints recorded from the live state, edited without re-teaching, saved by name, and
// played or approached through paths planned and checked here, off the control thread.
// Every edit (record, update, delete, move, new, load) can be undone, the last 50 of them.
class TeachSession {
 public:
  explicit TeachSession(TeachDeps deps);

  // One teach command (ParsedCommand::Target::kTeach); `done` runs once, maybe later.
  void handle(const ParsedCommand& command, TeachDone done);

  // The `program` message for a client that connects.
  [[nodiscard]] std::string program_message() const;
  [[nodiscard]] std::vector<store::Waypoint> waypoints() const;

  // Limits and checks of a path under the current parameters (also used by tests).
  [[nodiscard]] trajectory::PathLimits limits(const controller::ParamSet& params) const;
  [[nodiscard]] trajectory::PathChecks checks(const controller::ParamSet& params,
                                              const rt::StateSnapshot& state) const;

 private:
  TeachReply record(const TeachArgs& args);
  TeachReply update(const TeachArgs& args);
  TeachReply remove(const TeachArgs& args);
  TeachReply move(const TeachArgs& args);
  TeachReply save(const TeachArgs& args);
  TeachReply load(const TeachArgs& args);
  void start_path(const std::string& name, std::optional<int> from, bool step, TeachDone done);
  void step(TeachDone done);
  TeachReply undo();
  // Keeps the program as it is now (mutex_ held), so that `undo` can return to it.
  void remember(std::string what);
  void changed();  // the program changed (mutex_ held): broadcast it after the reply
  void finish(TeachDone& done, const TeachReply& reply);

  TeachDeps deps_;
  mutable std::mutex mutex_;
  std::string name_;
  bool saved_ = true;
  std::vector<store::Waypoint> waypoints_;
  struct UndoStep {
    std::string what;  // "delete waypoint 3": what undoing takes back
    std::string name;
    bool saved = true;
    std::vector<store::Waypoint> waypoints;
  };
  std::vector<UndoStep> undo_;  // oldest first, at most kMaxUndo
  std::uint64_t next_path_id_ = 1;
  std::string pending_program_;
};

}  // namespace krhr::server
