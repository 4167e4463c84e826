// The comparison report (issue 8): every section is filled from a run folder, a section
// whose inputs are missing says so, and the page renders in a real browser (headless
// Chromium) with every image loaded and no console message.
//
// The run folder is made in seconds with the point driver instead of the DEM: `soilprobe
// drive` writes the same files and columns as the DEM subcommands (docs/design.md), so the
// report cannot tell them apart, and every section (five envelope states for h(p,q), three
// lateral pressures for the failure line, stairs, yield) gets its input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "helpers.hpp"

namespace fs = std::filesystem;
using soilprobe::test::count;
using soilprobe::test::fresh_dir;
using soilprobe::test::run_shell;
using soilprobe::test::slurp;
using soilprobe::test::soilprobe_exe;

namespace {

/// Headless Chromium, or "" when it is not installed.
std::string find_chromium() {
  if (const char* env = std::getenv("SOILPROBE_CHROMIUM")) return env;
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (::access(p, X_OK) == 0) return p;
  return "";
}

bool under_ci() {
  const char* ci = std::getenv("CI");
  return ci && *ci && std::string(ci) != "false" && std::string(ci) != "0";
}

/// Skips the test when Chromium is absent outside CI; under CI its absence is a failure
/// (scripts/debian-packages.txt installs it).
#define REQUIRE_CHROMIUM(var)                                                            \
  const std::string var = find_chromium();                                               \
  if (var.empty()) {                                                                     \
    if (under_ci()) FAIL() << "chromium is not installed but CI is set (apt-get install chromium)"; \
    GTEST_SKIP() << "chromium is not installed (Debian package chromium); CI is not set";  \
  }

struct Rendered {
  std::string dom;      ///< the DOM after the page's load handlers ran
  std::string console;  ///< Chromium's log lines from the page's console
  int code = -1;
};

/// Opens `page` in headless Chromium and dumps the DOM. --virtual-time-budget lets the page
/// finish loading (and its load handler run) before the dump; --enable-logging=stderr writes
/// every console message of the page as a line containing ":CONSOLE" (any level).
Rendered render(const std::string& chromium, const fs::path& page, const fs::path& work) {
  const fs::path log = work / "chromium.log", profile = work / "chromium-profile";
  const std::string cmd = chromium + " --headless --no-sandbox --disable-gpu --no-first-run "
                          "--user-data-dir=" + profile.string() +
                          " --virtual-time-budget=20000 --enable-logging=stderr --v=0 --dump-dom "
                          "'file://" + fs::absolute(page).string() + "' 2>'" + log.string() + "'";
  const auto r = run_shell(cmd);
  Rendered out;
  out.code = r.code;
  out.dom = r.output;
  const std::string all = slurp(log);
  std::size_t start = 0;
  while (start < all.size()) {
    const std::size_t end = all.find('\n', start);
    const std::string line = all.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (line.find(":CONSOLE") != std::string::npos) out.console += line + "\n";
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

/// The integer value of attribute `name` on <body>, or -1.
int body_attribute(const std::string& dom, const std::string& name) {
  std::smatch m;
  const std::regex re("<body[^>]*\\s" + name + "=\"([0-9]+)\"");
  if (!std::regex_search(dom, m, re)) return -1;
  return std::stoi(m[1]);
}

class Report : public ::testing::Test {
 protected:
  static fs::path run_dir;
  static std::string setup_log;

  // One run folder for every test of the suite: the driver runs and calibration take seconds.
  static void SetUpTestSuite() {
    run_dir = fresh_dir("report_run");
    const std::string sp = soilprobe_exe();
    std::vector<std::string> cmds;
    for (const char* q : {"0", "24e3", "48e3", "72e3", "96e3"})
      cmds.push_back(sp + " drive --material ep2z probe --p 160e3 --q " + q +
                     " --directions 12 --out dem/probe/q" + q);
    for (const char* l : {"80", "160", "320"})
      cmds.push_back(sp + " drive --material ep2z biaxial --lateral " + std::string(l) +
                     "e3 --axial-strain 0.05 --out dem/biaxial/" + l + "kPa");
    cmds.push_back(sp + " drive --material drucker-prager biaxial --lateral 160e3 --axial-strain 0.05 "
                        "--out driver/drucker-prager/160kPa");
    cmds.push_back(sp + " drive --material wu-bauer stairs --out dem/stairs");
    cmds.push_back(sp + " drive --material wu-bauer yield --directions 8 --out dem/yield");
    std::string envelopes;
    for (const char* q : {"0", "24e3", "48e3", "72e3", "96e3"})
      envelopes += std::string(envelopes.empty() ? "" : ",") + "dem/probe/q" + q + "/envelope.csv";
    cmds.push_back(sp + " calibrate --envelope " + envelopes +
                   " --biaxial dem/biaxial/80kPa/biaxial.csv,dem/biaxial/160kPa/biaxial.csv,"
                   "dem/biaxial/320kPa/biaxial.csv --stairs dem/stairs/stairs.csv "
                   "--yield dem/yield/yield.csv --out calibration");
    cmds.push_back(sp + " report --run . --out report");
    for (const auto& c : cmds) {
      const auto r = run_shell("cd '" + run_dir.string() + "' && " + c + " 2>&1");
      setup_log += "$ " + c + "\n" + r.output;
      if (r.code != 0) {
        setup_log += "FAILED with exit code " + std::to_string(r.code) + "\n";
        return;
      }
    }
  }
  void SetUp() override {
    ASSERT_TRUE(fs::exists(run_dir / "report" / "index.html")) << setup_log;
  }
  static std::string page() { return slurp(run_dir / "report" / "index.html"); }
};
fs::path Report::run_dir;
std::string Report::setup_log;

}  // namespace

TEST_F(Report, EverySectionIsFilled) {
  const std::string html = page();
  EXPECT_NE(html.find("data-section-errors='0'"), std::string::npos) << setup_log;
  for (const char* id : {"sample", "biaxial", "envelopes", "hpq", "failure", "d2w", "superposition",
                         "yield", "params", "paper", "provenance"})
    EXPECT_NE(html.find(std::string("<h2 id='") + id + "'"), std::string::npos) << id;
  // Only the sample is absent from this run folder (and the FE curves).
  EXPECT_NE(html.find("Not in this run: sample/sample.json"), std::string::npos);
  for (const char* filled : {"the h(p,q) fit", "the failure-line fit", "dem/stairs/stairs.csv",
                             "dem/yield/yield.csv", "calibration/params.json (stage calibrate)",
                             "point-driver biaxial"})
    EXPECT_EQ(html.find(std::string("Not in this run: ") + filled), std::string::npos) << filled;
  // Figures: biaxial, envelopes, h(p,q), failure line, d2W, superposition, yield.
  EXPECT_GE(count(html, "<img "), 7u);
  EXPECT_EQ(count(html, "<img "), count(html, "src='data:image/png;base64,"));
  // Self-contained: nothing is fetched from a network.
  EXPECT_EQ(html.find("src='http"), std::string::npos);
  EXPECT_EQ(html.find("href='http"), std::string::npos);
  // The paper's values beside ours, each with its section.
  for (const char* s : {"Sec. VI Instabilities, Eq. (hardening2)", "Sec. VI Instabilities, Eq. (fline)",
                        "Sec. V.A Superposition principle", "Sec. V.C Yield function",
                        "Sec. IV.C Molecular dynamics simulation"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  // Provenance: the files, the command lines that wrote them.
  EXPECT_NE(html.find("calibrate --envelope"), std::string::npos);
  EXPECT_NE(html.find("dem/probe/q0/envelope.csv"), std::string::npos);
}

TEST_F(Report, CalibratedParametersHaveUncertainties) {
  const std::string html = page();
  for (const char* p : {"<td>h0</td>", "<td>q0</td>", "<td>eta</td>", "<td>vartheta</td>", "<td>q_c</td>",
                        "<td>beta</td>", "<td>M11</td>", "<td>L11</td>"})
    EXPECT_NE(html.find(p), std::string::npos) << p;
  EXPECT_NE(html.find("95 % interval"), std::string::npos);
  EXPECT_NE(html.find(" +- "), std::string::npos);  // value +- standard error in the comparison
}

TEST_F(Report, RendersInChromiumWithEveryImageAndNoConsoleMessage) {
  REQUIRE_CHROMIUM(chromium);
  const Rendered r = render(chromium, run_dir / "report" / "index.html", run_dir);
  ASSERT_EQ(r.code, 0) << r.dom;
  const int images = body_attribute(r.dom, "data-images");
  EXPECT_GE(images, 7) << "the load handler did not run, or too few images";
  EXPECT_EQ(body_attribute(r.dom, "data-images-loaded"), images) << "an image did not load";
  EXPECT_EQ(body_attribute(r.dom, "data-section-errors"), 0);
  EXPECT_EQ(r.console, "") << "console messages of the page";
  EXPECT_NE(r.dom.find("soilprobe comparison report"), std::string::npos);
}

// The browser check itself must be able to fail: a broken image and a console error.
TEST(ReportBrowserCheck, SeesABrokenImageAndAConsoleError) {
  REQUIRE_CHROMIUM(chromium);
  const fs::path dir = fresh_dir("report_broken");
  const std::string page =
      "<!DOCTYPE html><html><head><script>"
      "window.addEventListener('load',function(){var n=0;for(var i=0;i<document.images.length;i++)"
      "if(document.images[i].complete&&document.images[i].naturalWidth>0)n++;"
      "document.body.setAttribute('data-images',String(document.images.length));"
      "document.body.setAttribute('data-images-loaded',String(n));});"
      "console.error('deliberate');</script></head><body>"
      "<img src='data:image/png;base64,AAAA'></body></html>";
  {
    std::ofstream f(dir / "bad.html");
    f << page;
  }
  const Rendered r = render(chromium, dir / "bad.html", dir);
  EXPECT_EQ(body_attribute(r.dom, "data-images"), 1);
  EXPECT_EQ(body_attribute(r.dom, "data-images-loaded"), 0);
  EXPECT_NE(r.console.find("deliberate"), std::string::npos) << r.console;
}

TEST(ReportInputs, AnEmptyRunFolderGivesAReportThatNamesWhatIsMissing) {
  const fs::path dir = fresh_dir("report_empty");
  const auto r = run_shell("cd '" + dir.string() + "' && " + soilprobe_exe() +
                           " report --run . --out report 2>&1");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string html = slurp(dir / "report" / "index.html");
  EXPECT_NE(html.find("data-section-errors='0'"), std::string::npos);
  for (const char* what : {"sample/sample.json (stage sample)", "biaxial.csv files", "envelope.csv files",
                           "dem/stairs/stairs.csv (stage dem, subcommand stairs)", "dem/yield/yield.csv (stage dem, subcommand yield)",
                           "calibration/params.json (stage calibrate)"})
    EXPECT_NE(html.find(std::string("Not in this run: ") + what), std::string::npos) << what;
  EXPECT_EQ(count(html, "<img "), 0u);
}

TEST(ReportInputs, AMissingRunFolderIsAnInputError) {
  const auto r = run_shell(soilprobe_exe() + " report --run /nonexistent/soilprobe/run --out /tmp/x 2>&1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--run"), std::string::npos) << r.output;
}

TEST(ReportInputs, AnImplausibleValueIsPrintedWithItsReason) {
  // A biaxial summary with an in-plane Poisson ratio outside (0, 1), a test that never dilated
  // and one whose dashpots carry 3 % of its peak q,
  // a fit whose standard error is null (a rank-deficient covariance) and a law whose own
  // Poisson ratio is outside (0, 0.5): each value is
  // shown with the reason it cannot be a physical result, a plausible one without.
  const fs::path dir = fresh_dir("report_implausible");
  fs::create_directories(dir / "dem" / "biaxial" / "160kPa");
  fs::create_directories(dir / "calibration");
  {
    std::ofstream f(dir / "dem" / "biaxial" / "160kPa" / "summary.json");
    f << R"({"program": "biaxial", "material": "dem", "lateral_Pa": 160000, "friction_angle_deg": 23.0,
             "dilatancy_angle_deg": -1.5, "poisson_initial": 1.2, "peak_q_over_p": 0.39,
             "viscous_q_share_at_peak": 0.031})";
  }
  {
    std::ofstream f(dir / "calibration" / "params.json");
    f << R"({"plastic_modulus": {"parameters": [{"name": "h0", "value": 1.45e7, "std_error": null},
                                                {"name": "eta", "value": 2.7, "std_error": 0.04}]},
             "failure_line": {"parameters": [{"name": "q_c", "value": 3.4e5, "std_error": 1e4}]},
             "models": {"drucker-prager": {"cmname": "SP_DP", "parameters": [
                 {"name": "nu", "value": 0.7, "std_error": 0.01, "fitted": true}]}}})";
  }
  const auto r = run_shell("cd '" + dir.string() + "' && " + soilprobe_exe() + " report --run . --out report 2>&1");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string html = slurp(dir / "report" / "index.html");
  EXPECT_NE(html.find("1.2 [implausible: outside (0, 1), the range of the in-plane ratio]"), std::string::npos);
  EXPECT_NE(html.find("-1.5 [implausible: not positive: the test never dilated]"), std::string::npos);
  EXPECT_NE(html.find("14.5 +- ? [implausible: no standard error (rank-deficient or NaN covariance)]"),
            std::string::npos);
  EXPECT_NE(html.find("0.031 [implausible: the dashpots carry over 1 % of q: not a quasi-static stress]"),
            std::string::npos);
  EXPECT_EQ(html.find("23 [implausible"), std::string::npos) << "a plausible angle is flagged";
  // Values proportional to q beside the paper's in both readings of its q.
  EXPECT_NE(html.find("0.34 +- 0.01 MPa with q = (s1 - s2)/2; 0.68 +- 0.02 MPa with the paper&#x27;s q = s1 - s2"),
            std::string::npos);
  EXPECT_NE(html.find("160000 Pa: 0.39 with q = (s1 - s2)/2; 0.78 with the paper&#x27;s q = s1 - s2"),
            std::string::npos);
  EXPECT_NE(html.find("2.7 +- 0.04"), std::string::npos);
  EXPECT_NE(html.find("0.7 [implausible: outside (0, 0.5)]"), std::string::npos) << "a law's own Poisson ratio";
}

// The report script is started without a shell: its arguments reach it as they are, however
// they are spelled (quotes, $(...), ;), and its exit code is the command's.
TEST(ReportCommand, TheScriptIsStartedWithoutAShellAndItsExitCodePassedOn) {
  const fs::path work = fresh_dir("report_spawn");
  const fs::path run = work / "run 'a'; $(touch pwned) `touch pwned2`";
  fs::create_directories(run);
  const fs::path fake = work / "fake-python";
  {
    std::ofstream f(fake);
    f << "#!/bin/sh\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done > \"" << (work / "args.txt").string()
      << "\"\nexit 7\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  // (SOILPROBE_PYTHON would replace --python.)
  const auto r = run_shell("cd '" + work.string() + "' && env -u SOILPROBE_PYTHON " + soilprobe_exe() + " report --python '" + fake.string() +
                           "' --run \"" + std::string("run 'a'; \\$(touch pwned) \\`touch pwned2\\`") + "\" --out rep 2>&1");
  EXPECT_EQ(r.code, 7) << r.output;
  const std::string args = slurp(work / "args.txt");
  EXPECT_NE(args.find("--run\nrun 'a'; $(touch pwned) `touch pwned2`\n--out\nrep\n"), std::string::npos) << args;
  EXPECT_FALSE(fs::exists(work / "pwned"));
  EXPECT_FALSE(fs::exists(work / "pwned2"));
  // An interpreter that does not exist is named (bad input).
  const auto missing = run_shell("env -u SOILPROBE_PYTHON " + soilprobe_exe() + " report --python /nonexistent/python3 --run '" + work.string() +
                                 "' --out '" + (work / "rep").string() + "' 2>&1");
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_NE(missing.output.find("/nonexistent/python3"), std::string::npos) << missing.output;
}
