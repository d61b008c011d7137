// The cablekit command (docs/cli.md): each subcommand lives in an apps/cmd_*.cpp file.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cablekit/error.hpp"
#include "cablekit/model/load.hpp"
#include "commands.hpp"

namespace {

/// The deepest subcommand the parser entered (the application itself when none).
CLI::App* activeCommand(CLI::App& app) {
  CLI::App* c = &app;
  for (;;) {
    const auto subs = c->get_subcommands();
    if (subs.empty()) return c;
    c = subs.front();
  }
}

/// "cablekit ik" for the subcommand c.
std::string commandPath(const CLI::App* c) {
  std::string p;
  for (; c != nullptr; c = c->get_parent()) p = c->get_parent() ? " " + c->get_name() + p : p;
  return "cablekit" + p;
}

/// Every option name c accepts ("--pose", "-h"), its parents' included.
std::vector<std::string> optionNames(const CLI::App* c) {
  std::vector<std::string> names;
  for (; c != nullptr; c = c->get_parent())
    for (const CLI::Option* o : c->get_options()) {
      for (const auto& l : o->get_lnames()) names.push_back("--" + l);
      for (const auto& s : o->get_snames()) names.push_back("-" + s);
    }
  return names;
}

/// Names of c's subcommands.
std::vector<std::string> subcommandNames(const CLI::App* c) {
  std::vector<std::string> names;
  for (const CLI::App* s : c->get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(s->get_name());
  return names;
}

/// " (did you mean 'x'?)" for the closest of `valid` to `word`, or nothing.
std::string suggestion(const std::string& word, const std::vector<std::string>& valid) {
  if (valid.empty()) return "";
  return fmt::format(" (did you mean '{}'?)", cablekit::closestName(word, valid));
}

/// A parse error of CLI11 in the documented form "<command>: what[; did you mean]; see --help".
std::string describeParseError(CLI::App& app, const CLI::ParseError& e) {
  CLI::App* c = activeCommand(app);
  const std::string where = commandPath(c);
  std::string what = e.what();
  if (!what.empty()) what[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(what[0])));
  std::vector<std::string> extra = c->remaining();
  if (extra.empty()) extra = app.remaining(true);
  // By exit code: CLI11 names some errors after the command that raised them.
  const int code = e.get_exit_code();
  const bool extras = code == static_cast<int>(CLI::ExitCodes::ExtrasError);
  const bool required = code == static_cast<int>(CLI::ExitCodes::RequiredError);
  if ((extras || required) && !extra.empty()) {
    // Unknown options (first), unknown subcommands, or arguments beyond the positional ones.
    std::string w = extra.front();
    for (const auto& x : extra)
      if (x.rfind("-", 0) == 0) {
        w = x;
        break;
      }
    if (w.rfind("-", 0) == 0) {
      const std::string opt = w.substr(0, w.find('='));
      return fmt::format("{}: unknown option '{}'{}", where, opt, suggestion(opt, optionNames(c)));
    }
    const auto subs = subcommandNames(c);
    if (!subs.empty())
      return fmt::format("{}: unknown command '{}'{}; commands: {}", where, w, suggestion(w, subs),
                         fmt::join(subs, ", "));
    return fmt::format("{}: unexpected argument '{}'", where, w);
  }
  if (code == static_cast<int>(CLI::ExitCodes::ConversionError)) {
    // "Could not convert: --points = 1e9": say what the option takes.
    const std::string head = "Could not convert: ";
    const std::string msg = e.what();
    const size_t eq = msg.find(" = ");
    if (msg.rfind(head, 0) == 0 && eq != std::string::npos) {
      const std::string opt = msg.substr(head.size(), eq - head.size());
      const std::string value = msg.substr(eq + 3);
      const CLI::Option* o = c->get_option_no_throw(opt);
      const std::string type = o ? o->get_type_name() : "";
      return fmt::format("{}: {}: '{}' is not {}", where, opt, value,
                         type == "INT" ? "a whole number (such as 101)"
                         : type == "FLOAT"
                             ? "a number"
                             : "a valid value" + (type.empty() ? "" : " (" + type + ")"));
    }
  }
  if (required && c == &app)
    return fmt::format("a command is required: {}", fmt::join(subcommandNames(c), ", "));
  return fmt::format("{}: {}", where, what);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cablekit: cable-driven parallel robots for limb rehabilitation"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "cablekit 0.1.0");
  int rc = 0;
  cablekit::cli::addRobotCommands(app, rc);
  cablekit::cli::addKinematicsCommands(app, rc);
  cablekit::cli::addWorkspaceCommands(app, rc);
  cablekit::cli::addStaticsCommands(app, rc);
  cablekit::cli::addDesignCommands(app, rc);
  cablekit::cli::addExerciseCommands(app, rc);
  cablekit::cli::addSimulateCommands(app, rc);
  cablekit::cli::addRunCommands(app, rc);
  cablekit::cli::addImportCommands(app, rc);
  cablekit::cli::addDrawCommands(app, rc);
  cablekit::cli::addVisionCommands(app, rc);
  cablekit::cli::addLogCommands(app, rc);
  cablekit::cli::addAutotuneCommands(app, rc);
  cablekit::cli::addServeCommands(app, rc);
  try {
    app.parse(argc, argv);  // runs the chosen subcommand's callback
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "cablekit: error: " << describeParseError(app, e) << "; see '"
              << commandPath(activeCommand(app)) << " --help'\n";
    return 2;
  } catch (const cablekit::Error& e) {
    std::cerr << "cablekit: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cablekit: internal error: " << e.what() << "\n";
    return 70;
  }
  return rc;
}
