// `spacehil report`: the whole chain on a short real run (validation, figure-7 frames, the
// Python figures and page), reuse of a current validation file, and clear errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "support/cli.hpp"

namespace {
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("spacehil_cli_report_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool is_png(const fs::path& p) {
  const std::string b = slurp(p);
  return b.size() > 1000 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

TEST(CliReport, ShortRunGivesEveryFigureAndAPageThatLinksOnlyExistingFiles) {
  const fs::path dir = temp_dir("run");
  auto r = spacehil::test::run_cli("run --duration 3 --quiet --out '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path log = dir / "paper.h5", out = dir / "report";
  r = spacehil::test::run_cli("report '" + log.string() + "' --out '" + out.string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find((out / "index.html").string()), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(dir / "paper.validation.h5"));
  // Figure 7 at the start, thirds and end of the 3 s run; figures 8-17 as PNG and SVG.
  for (const char* t : {"00.0", "01.0", "02.0", "03.0"})
    EXPECT_TRUE(is_png(out / "frames" / (std::string("fig07_testbed_t") + t + ".png"))) << t;
  EXPECT_TRUE(is_png(out / "frames" / "fig07.png"));
  int figures = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, std::regex("fig(0[89]|1[0-7])_.*\\.png"))) {
      ++figures;
      EXPECT_TRUE(is_png(e.path())) << name;
      fs::path svg = e.path();
      svg.replace_extension(".svg");
      EXPECT_NE(slurp(svg).find("<svg"), std::string::npos) << svg;
    }
  }
  EXPECT_EQ(figures, 10);
  const std::string html = slurp(out / "index.html");
  // href="..." / src='...' targets (a plain scan: std::regex recurses too deep on megabytes of
  // base64 image data).
  int refs = 0;
  for (const std::string key : {"href=", "src="}) {
    for (std::size_t p = html.find(key); p != std::string::npos; p = html.find(key, p + 1)) {
      const std::size_t q = p + key.size();
      if (q >= html.size() || (html[q] != '"' && html[q] != '\'')) continue;
      const std::size_t end = html.find(html[q], q + 1);
      const std::string target = html.substr(q + 1, end - q - 1);
      if (target.empty() || target[0] == '#' || target.rfind("data:", 0) == 0) continue;
      ++refs;
      EXPECT_TRUE(fs::exists(out / target)) << target;
    }
  }
  EXPECT_GT(refs, 10);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);  // self-contained

  // A current validation file is reused, not recomputed.
  const auto stamp = fs::last_write_time(dir / "paper.validation.h5");
  r = spacehil::test::run_cli("report '" + log.string() + "' --out '" + out.string() + "' --quiet --no-frames");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(fs::last_write_time(dir / "paper.validation.h5"), stamp);
}

TEST(CliReport, BadInputIsAClearErrorWithExitCode2) {
  const fs::path dir = temp_dir("bad");
  const fs::path junk = dir / "junk.h5";
  std::ofstream(junk) << "not a log";
  auto r = spacehil::test::run_cli("report '" + junk.string() + "' --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("junk.h5"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Traceback"), std::string::npos) << r.err;
  r = spacehil::test::run_cli("report '" + (dir / "none.h5").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.h5"), std::string::npos) << r.err;
  r = spacehil::test::run_cli("run --duration 0.5 --quiet --out '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0);
  // A short but whole run reports; the same log cut short (a copy that lost its end) is named.
  r = spacehil::test::run_cli("report '" + (dir / "paper.h5").string() + "' --quiet --no-frames");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const fs::path cut = dir / "cut.h5";
  {
    const std::string bytes = slurp(dir / "paper.h5");
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  }
  r = spacehil::test::run_cli("report '" + cut.string() + "' --quiet --no-frames");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, 1) << "a bad log is bad input, not an unexpected failure: " << r.err;
  EXPECT_NE(r.err.find("cut.h5"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Traceback"), std::string::npos) << r.err;
}

TEST(CliReport, MissingPythonPackageIsNamed) {
  const fs::path dir = temp_dir("nopy");
  auto r = spacehil::test::run_cli("run --duration 0.2 --quiet --out '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0);
  // The child inherits this process's environment.
  ::setenv("SPACEHIL_PYTHON_DIR", dir.c_str(), 1);
  r = spacehil::test::run_cli("report '" + (dir / "paper.h5").string() + "' --quiet");
  ::unsetenv("SPACEHIL_PYTHON_DIR");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("SPACEHIL_PYTHON_DIR"), std::string::npos) << r.err;
}

}  // namespace
