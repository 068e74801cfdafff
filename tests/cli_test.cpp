// The pipelay program as a user meets it: options, validation before any solve, output folders
// that are never overwritten silently. (1 rank against 2: tests/two_ranks.sh, run by ctest.)
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "test_files.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr together
};

// Runs a command in a clean environment: the tests may run under mpirun, and what Open MPI put in
// their environment would make the child believe it was started by mpirun too.
Result run(const std::string& command) {
  const char* path = std::getenv("PATH");
  const std::string clean = "env -i PATH='" + std::string(path ? path : "/usr/bin:/bin") +
                            "' OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ";
  Result r;
  FILE* pipe = popen((clean + command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) r.output.append(buffer, n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string scene(const std::string& name) {
  return std::string(PIPELAY_SOURCE_DIR) + "/inputs/" + name;
}

fs::path freshFolder(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("pipelay_cli_" + name);
  fs::remove_all(p);
  return p;
}

const std::string kBinary = PIPELAY_BINARY;

TEST(Cli, HelpDocumentsOptionsAndSceneFormat) {
  const Result r = run(kBinary + " --help");
  EXPECT_EQ(r.status, 0);
  for (const char* word : {"--check", "-o OUTDIR", "--overwrite", "sections", "line_load"})
    EXPECT_NE(r.output.find(word), std::string::npos) << word;
}

TEST(Cli, CheckValidatesWithoutSolving) {
  const Result r = run(kBinary + " --check " + scene("cantilever_roll_up.yaml"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("valid"), std::string::npos);
}

TEST(Cli, BadSceneIsRejectedWithFileLineAndKeyBeforeAnySolve) {
  const fs::path dir = freshFolder("bad");
  fs::create_directories(dir);
  const fs::path bad = dir / "bad.yaml";
  std::ofstream(bad) << "sections:\n  - name: s\n    outer_diameter: 0.3\n    wall_thickness: 0.2\n"
                        "    youngs_modulus: -1\n    poisson_ratio: 0.3\n    density: 7850\n"
                        "lines:\n  - {name: p, section: s, start: [0,0,0], end: [1,0,0], elemnts: 2}\n"
                        "modules: {beam: {}}\nstages: [{name: a, load_steps: 1}]\n";
  const Result r = run(kBinary + " " + bad.string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("bad.yaml:4:21: sections[0].wall_thickness"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad.yaml:5:21: sections[0].youngs_modulus"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'elements'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nothing was solved"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, RefusesToOverwriteResultsWithoutFlag) {
  const fs::path out = freshFolder("overwrite");
  ASSERT_EQ(run(kBinary + " --quiet " + scene("cantilever_roll_up.yaml") + " -o " + out.string()).status, 0);
  const fs::path nodes = out / "01_roll" / "nodes.csv";
  ASSERT_TRUE(fs::exists(nodes));
  const auto written = fs::last_write_time(nodes);
  const Result again = run(kBinary + " --quiet " + scene("cantilever_roll_up.yaml") + " -o " + out.string());
  EXPECT_EQ(again.status, 1);
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  EXPECT_EQ(fs::last_write_time(nodes), written);
  EXPECT_EQ(run(kBinary + " --quiet --overwrite " + scene("cantilever_roll_up.yaml") + " -o " +
                out.string()).status, 0);
}

// The summary without its "time ..." lines (wall times differ from run to run), its folder and
// where its solver ran ("cpu: ...").
std::string figures(const std::string& output) {
  std::string out, line;
  for (char c : output) {
    line += c;
    if (c != '\n') continue;
    if (line.rfind("time ", 0) != 0 && line.rfind("results: ", 0) != 0 && line.rfind("cpu: ", 0) != 0)
      out += line;
    line.clear();
  }
  return out;
}

// --cpu: a bad request is refused before anything runs; each placement says where the solver
// went (or why it was not pinned) and gives the same results, to the last printed digit.
TEST(Cli, CpuPlacesTheSolverAndTheResultsStayTheSame) {
  for (const char* bad : {"fast", "1x", "-2"}) {
    const Result r = run(kBinary + " --cpu " + bad + " " + scene("hanging_pipe_catenary.yaml"));
    EXPECT_EQ(r.status, 1) << bad;
    EXPECT_NE(r.output.find("--cpu needs auto, any or a CPU number"), std::string::npos) << r.output;
  }
  std::string summary[3];
  const char* requests[3] = {"auto", "any", "0"};
  const char* says[3] = {"cpu: ", "cpu: not pinned (--cpu any)", "cpu: solver on CPU 0"};
  for (int i = 0; i < 3; ++i) {
    const fs::path out = freshFolder(std::string("cpu_") + requests[i]);
    const Result r = run(kBinary + " --cpu " + requests[i] + " " +
                         scene("hanging_pipe_catenary.yaml") + " -o " + out.string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(r.output.rfind(says[i], 0), 0u) << r.output.substr(0, 200);
    summary[i] = figures(r.output);
  }
  EXPECT_EQ(summary[0], summary[1]);
  EXPECT_EQ(summary[0], summary[2]);
}

TEST(Cli, CoresChoosesOneOrTwoThreadsWithTheSameResults) {
  const Result bad = run(kBinary + " --cores 3 " + scene("hanging_pipe_catenary.yaml"));
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.output.find("--cores needs 1 or 2, not '3'"), std::string::npos) << bad.output;
  std::string summary[2];
  for (int cores = 1; cores <= 2; ++cores) {
    const fs::path out = freshFolder("cores" + std::to_string(cores));
    const Result r = run(kBinary + " --quiet --cores " + std::to_string(cores) + " " +
                         scene("hanging_pipe_catenary.yaml") + " -o " + out.string());
    ASSERT_EQ(r.status, 0) << r.output;
    summary[cores - 1] = figures(r.output);
  }
  EXPECT_NE(summary[0].find("reaction pipe.start Fz: "), std::string::npos) << summary[0];
  EXPECT_EQ(summary[0], summary[1]);  // every figure to the last printed digit
  const auto text = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const fs::path tmp = fs::temp_directory_path();
  const std::string nodes = text(tmp / "pipelay_cli_cores1" / "02_slacken" / "nodes.csv");
  EXPECT_FALSE(nodes.empty());
  EXPECT_EQ(nodes, text(tmp / "pipelay_cli_cores2" / "02_slacken" / "nodes.csv"));
}

TEST(Cli, SummaryReportsFiguresAndWhereTimeWent) {
  const fs::path out = freshFolder("summary");
  const Result r = run(kBinary + " --quiet " + scene("hanging_pipe_catenary.yaml") + " -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* line : {"\nreaction pipe.start Fz: 127222.97", "\ntime module beam: ",
                           "\ntime module gravity: ", "\ntime solver linear: ", "\ntime output: ",
                           "\ntime total: "})
    EXPECT_NE(r.output.find(line), std::string::npos) << line << "\n" << r.output;
  EXPECT_TRUE(fs::exists(out / "02_slacken" / "02_slacken.pvd") ||
              fs::exists(out / "02_slacken" / "slacken.pvd"));
}

}  // namespace

namespace {

TEST(Cli, RestartInAFreshProcessReproducesTheRunAndNeverOverwritesResults) {
  // The dynamic J-lay shortened to 5 s, a checkpoint every 20 steps.
  const fs::path dir = freshFolder("restart");
  fs::create_directories(dir);
  std::string text = pipelay::fileText(scene("paper/jlay_dynamic_8_5.yaml"));
  text.replace(text.find("duration: 180"), 13, "duration: 5\n    checkpoint_every: 20");
  std::ofstream(dir / "lay.yaml") << text;
  const std::string lay = (dir / "lay.yaml").string();
  const Result full = run(kBinary + " --quiet " + lay + " -o " + (dir / "full").string());
  ASSERT_EQ(full.status, 0) << full.output;
  const std::string checkpoint = (dir / "full/checkpoints/04_lay_step0000020.h5").string();
  ASSERT_TRUE(fs::exists(checkpoint));

  // Into the folder of the first run: refused, nothing touched.
  const std::string before = pipelay::fileText(dir / "full/04_lay/nodes.csv");
  const Result clash = run(kBinary + " --quiet " + lay + " -o " + (dir / "full").string() +
                           " --restart " + checkpoint);
  EXPECT_EQ(clash.status, 1) << clash.output;
  EXPECT_NE(clash.output.find("--overwrite"), std::string::npos) << clash.output;
  EXPECT_EQ(pipelay::fileText(dir / "full/04_lay/nodes.csv"), before);

  const Result resumed = run(kBinary + " --quiet " + lay + " -o " + (dir / "resumed").string() +
                             " --restart " + checkpoint);
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  // Same last frame, digit for digit (nodes.csv prints shortest round-trip doubles).
  EXPECT_EQ(pipelay::fileText(dir / "resumed/04_lay/nodes.csv"), before);

  const Result orphan = run(kBinary + " " + lay + " --from-stage lay");
  EXPECT_EQ(orphan.status, 1);
  EXPECT_NE(orphan.output.find("--from-stage needs --restart"), std::string::npos) << orphan.output;
  fs::remove_all(dir);
}

}  // namespace
