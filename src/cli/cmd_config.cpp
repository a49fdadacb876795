// clearbag config print: the whole system's configuration as JSON (system_config.hpp), the file
// form that --config reads on every command that runs the system.
#include <iostream>

#include "clearbag/core/errors.hpp"
#include "commands.hpp"
#include "system_config.hpp"

namespace clearbag::cli {

void add_config_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "config", "The system's configuration: every module's settings, one JSON file form");
  cmd->require_subcommand(1);
  auto* print = cmd->add_subcommand(
      "print",
      "Print the configuration as JSON (the defaults, or --config FILE over them): the file that "
      "--config reads on detect, track, sim trial, sim sweep, demo and lab aims (docs/config.md)");
  struct Opts {
    std::string section, config;
  };
  auto o = std::make_shared<Opts>();
  std::string sections;
  for (const auto& s : system_config_sections()) sections += (sections.empty() ? "" : ", ") + s;
  print->add_option("--section", o->section, "Print only this section: " + sections);
  add_config_option(print, o->config);
  print->callback([o, sections] {
    const nlohmann::json j = to_json(load_system_config(o->config));
    if (o->section.empty()) {
      std::cout << j.dump(2) << "\n";
    } else if (j.contains(o->section)) {
      std::cout << j.at(o->section).dump(2) << "\n";
    } else {
      throw InputError("--section " + o->section + ": no such section (sections: " + sections +
                       ")");
    }
  });
}

CLI::Option* add_config_option(CLI::App* cmd, std::string& path) {
  return cmd
      ->add_option("--config", path,
                   "The system's configuration file (JSON, any subset of `clearbag config "
                   "print`), over the defaults; flags given override it (docs/config.md)")
      ->check(CLI::ExistingFile);
}

}  // namespace clearbag::cli
