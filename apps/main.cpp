// spacehil command line. Subcommands are added by their modules' issues.
// Exit codes: 0 success, 2 bad command line or input, 3 failed run (robot or controller
// fault), 4 robot link lost (run_command.hpp: FRI receive timeout, session closed, quality
// below GOOD, safety stop), 130 interrupted run, 1 unexpected failure.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "campaign_command.hpp"
#include "compensation_command.hpp"
#include "excite_command.hpp"
#include "export_command.hpp"
#include "identify_command.hpp"
#include "model_command.hpp"
#include "render_command.hpp"
#include "report_command.hpp"
#include "run_command.hpp"
#include "validate_command.hpp"
#include "testbed_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"spacehil: hardware-in-the-loop validation of space-manipulator control"};
  app.require_subcommand(1);
  spacehil::app::ModelCommandOptions model_options;
  spacehil::app::add_model_command(app, model_options, std::cout);
  spacehil::app::RunCommandOptions run_options;
  spacehil::app::add_run_command(app, run_options, std::cout, std::cerr);
  spacehil::app::ExportCommandOptions export_options;
  spacehil::app::add_export_command(app, export_options, std::cout, std::cerr);
  spacehil::app::ValidateCommandOptions validate_options;
  spacehil::app::add_validate_command(app, validate_options, std::cout, std::cerr);
  spacehil::app::RenderCommandOptions render_options;
  spacehil::app::add_render_command(app, render_options, std::cout, std::cerr);
  spacehil::app::ReportCommandOptions report_options;
  spacehil::app::add_report_command(app, report_options, std::cout, std::cerr);
  spacehil::app::TestbedCommandOptions testbed_options;
  spacehil::app::add_testbed_command(app, testbed_options, std::cout, std::cerr);
  spacehil::app::ExciteCommandOptions excite_options;
  spacehil::app::add_excite_command(app, excite_options, std::cout, std::cerr);
  spacehil::app::IdentifyCommandOptions identify_options;
  spacehil::app::add_identify_command(app, identify_options, std::cout, std::cerr);
  spacehil::app::CompensationCommandOptions compensation_options;
  spacehil::app::add_compensation_command(app, compensation_options, std::cout, std::cerr);
  spacehil::app::CampaignCommandOptions campaign_options;
  spacehil::app::add_campaign_command(app, campaign_options, std::cout, std::cerr);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    // Point at the help of the (sub)command whose options were wrong: the top level lists none.
    std::string command = "spacehil";
    for (const CLI::App* sub = &app; !sub->get_subcommands().empty();) {
      sub = sub->get_subcommands().front();
      command += " " + sub->get_name();
    }
    std::cerr << "spacehil: error: " << e.what() << "\nRun '" << command << " --help' for the options.\n";
    return 2;
  } catch (const spacehil::app::RunFailure& e) {
    std::cerr << "spacehil: run failed: " << e.what() << '\n';
    return e.code();
  } catch (const spacehil::app::UsageError& e) {
    std::cerr << "spacehil: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "spacehil: unexpected failure: " << e.what() << '\n';
    return 1;
  } catch (...) {
    std::cerr << "spacehil: unexpected failure\n";
    return 1;
  }
  return 0;
}
