// forge-twin as a program: a bad case file, URL or channel prefix is a message naming it and exit
// status 2; SIGINT or SIGTERM ends it with exit status 0 after its final status. Runs the real
// binary on memq:// (no network).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {

using ::testing::HasSubstr;

const std::string kCase = std::string(FORGETWIN_SOURCE_DIR) + "/tests/twin/data/twin-673K.toml";

struct Child {
  pid_t pid = -1;
  int out = -1;  // read end of the child's stdout
  int err = -1;  // read end of the child's stderr
};

Child Start(const std::vector<std::string>& args) {
  int out[2], err[2];
  if (pipe(out) != 0 || pipe(err) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    dup2(err[1], STDERR_FILENO);
    close(out[0]);
    close(err[0]);
    std::vector<char*> argv;
    std::string program = FORGE_TWIN;
    argv.push_back(program.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  close(out[1]);
  close(err[1]);
  return Child{pid, out[0], err[0]};
}

// Reads `fd` until `needle` has been seen or the stream ends; returns what was read.
std::string ReadUntil(int fd, const std::string& needle) {
  std::string text;
  char buffer[512];
  while (needle.empty() || text.find(needle) == std::string::npos) {
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

int Wait(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

struct Result {
  int status;
  std::string out, err;
};

Result RunTwin(const std::vector<std::string>& args) {
  Child c = Start(args);
  Result r;
  r.err = ReadUntil(c.err, "");
  r.out = ReadUntil(c.out, "");
  r.status = Wait(c.pid);
  close(c.out);
  close(c.err);
  return r;
}

TEST(ForgeTwinCli, MissingCaseFileExitsWithStatus2NamingIt) {
  const Result r = RunTwin({"--case", "/nonexistent/press.toml", "--lcm-url", "memq://"});
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("/nonexistent/press.toml"));
}

TEST(ForgeTwinCli, MalformedCaseFileExitsWithStatus2NamingTheFileAndKey) {
  const std::string path = std::string(FORGETWIN_BINARY_DIR) + "/tests/twin/bad-case.toml";
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("[billet]\nmodel = \"axisymmetric\"\nradius_mm = -3\n", f);
  std::fclose(f);
  const Result r = RunTwin({"--case", path, "--lcm-url", "memq://"});
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("bad-case.toml"));
  EXPECT_THAT(r.err, HasSubstr("radius_mm"));
}

TEST(ForgeTwinCli, BadLcmUrlExitsWithStatus2NamingIt) {
  const Result r = RunTwin({"--case", kCase, "--lcm-url", "bogus://nowhere"});
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("'bogus://nowhere'"));
}

TEST(ForgeTwinCli, BadChannelPrefixExitsWithStatus2NamingIt) {
  const Result r = RunTwin({"--case", kCase, "--lcm-url", "memq://", "--channel-prefix", "A.B"});
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("'A.B'"));
}

TEST(ForgeTwinCli, SigtermStopsWithStatus0AfterTheFinalStatus) {
  Child c = Start({"--case", kCase, "--lcm-url", "memq://"});
  const std::string banner = ReadUntil(c.out, "\n");
  ASSERT_THAT(banner, HasSubstr("listening on memq:// for FORGE_PRESS_MEASUREMENT"));
  kill(c.pid, SIGTERM);
  const std::string rest = ReadUntil(c.out, "");
  EXPECT_EQ(Wait(c.pid), 0);
  EXPECT_THAT(rest, HasSubstr("stopped after 0 messages"));
  close(c.out);
  close(c.err);
}

TEST(ForgeTwinCli, SigintStopsWithStatus0) {
  Child c = Start({"--case", kCase, "--lcm-url", "memq://", "--channel-prefix", "FT_"});
  ASSERT_THAT(ReadUntil(c.out, "\n"), HasSubstr("FT_PRESS_MEASUREMENT"));
  kill(c.pid, SIGINT);
  ReadUntil(c.out, "");
  EXPECT_EQ(Wait(c.pid), 0);
  close(c.out);
  close(c.err);
}

}  // namespace
