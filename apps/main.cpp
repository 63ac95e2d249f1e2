// spacehil command line. Subcommands are added by their modules' issues.
#include <CLI/CLI.hpp>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"spacehil: hardware-in-the-loop validation of space-manipulator control"};
  app.require_subcommand(1);
  auto* model_cmd = app.add_subcommand("model", "print model quantities as JSON");
  model_cmd->callback([] { std::cout << "{}\n"; });
  CLI11_PARSE(app, argc, argv);
  return 0;
}
