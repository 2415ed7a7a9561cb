// forge-log-convert IN.csv OUT.lcmlog [--channel NAME]
//
// Converts a CSV press log (shared/data/README.md) into an LCM log of lcmt_press_measurement,
// one event per row, each stamped with the row's press time, so that lcm-logplayer or the twin's
// replay can play it back. Exit status: 0 on success, 2 on bad input (usage, an unreadable or
// malformed CSV), 1 if the output cannot be written.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>

#include "replay/presslog/csv_reader.hpp"
#include "replay/presslog/lcm_log.hpp"

namespace {

constexpr int kExitOutputError = 1;
constexpr int kExitBadInput = 2;

struct Options {
  std::string input_csv;
  std::string output_log;
  std::string channel = forgetwin::presslog::kDefaultPressChannel;
};

// Returns the exit status, or -1 when the arguments parsed and the conversion should run.
int ParseArguments(CLI::App& app, Options& options, int argc, char** argv) {
  app.add_option("IN.csv", options.input_csv, "CSV press log to read")->required();
  app.add_option("OUT.lcmlog", options.output_log, "LCM log to write (replaced if it exists)")
      ->required();
  app.add_option("--channel", options.channel, "LCM channel of the measurements")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message and the usage to stderr
    return kExitBadInput;
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  namespace presslog = forgetwin::presslog;
  CLI::App app{"Convert a CSV press log into an LCM log of press measurements (press time)."};
  Options options;
  if (const int status = ParseArguments(app, options, argc, argv); status >= 0) return status;

  std::vector<presslog::PressSample> samples;
  try {
    presslog::CheckChannel(options.channel);
    samples = presslog::ReadPressCsv(options.input_csv);
  } catch (const std::exception& e) {
    std::cerr << "forge-log-convert: error: " << e.what() << '\n';
    return kExitBadInput;
  }
  try {
    const std::int64_t written =
        presslog::WritePressLog(options.output_log, samples, options.channel);
    std::cout << "forge-log-convert: wrote " << written << " samples from " << options.input_csv
              << " to " << options.output_log << " on channel " << options.channel << '\n';
  } catch (const std::exception& e) {
    std::cerr << "forge-log-convert: error: " << e.what() << '\n';
    std::error_code ignored;  // a half-written log must not pass for a converted one
    std::filesystem::remove(options.output_log, ignored);
    return kExitOutputError;
  }
  return 0;
}
