// SPDX-License-Identifier: MIT
// The set-up errors of setup_errors.hpp built with -fno-exceptions and KIIP_USE_EXCEPTIONS=0
// (no Boost.Test, which needs exceptions). Each Status case must return a non-Ok Status with
// its reason, in this process, without aborting; each ok case must return Ok. Each fail case
// runs in a child process whose fail handler sends the message to the parent and exits 0:
// it must reach the handler, with its message (returning normally, exiting otherwise or
// crashing fails). Each loader case's try* form must return its Status in this process, and
// its throwing form, in a child, must reach the handler with the same message. Exit code 0
// when every check passed, 1 otherwise.
#include <kiip/config.hpp>

#if KIIP_USE_EXCEPTIONS || defined(__cpp_exceptions) || defined(__EXCEPTIONS)
#error "this test must be built with -fno-exceptions and KIIP_USE_EXCEPTIONS=0"
#endif

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "setup_errors.hpp"

namespace {

int failures = 0;
int checks = 0;

#define KIIP_NOEXC_CHECK(condition, name, ...)                       \
  do {                                                               \
    ++checks;                                                        \
    if (!(condition)) {                                              \
      ++failures;                                                    \
      std::fprintf(stderr, "FAILED: %s: ", name);                    \
      std::fprintf(stderr, __VA_ARGS__);                             \
      std::fputc('\n', stderr);                                      \
    }                                                                \
  } while (false)

int message_pipe = -1;

void sendAndExit(std::string_view message) noexcept {
  const char* p = message.data();
  std::size_t left = message.size();
  while (left > 0) {
    const ssize_t n = ::write(message_pipe, p, left);
    if (n <= 0) ::_exit(3);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  ::_exit(0);
}

/// Runs `run` in a child whose fail handler writes the message to a pipe and exits 0.
/// Returns the child's exit code (or 128 + signal), with the message in `message`.
int runInChild(void (*run)(), std::string& message) {
  int fds[2];
  if (::pipe(fds) != 0) return -1;
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    ::close(fds[0]);
    message_pipe = fds[1];
    kiip::setFailHandler(&sendAndExit);
    run();
    ::_exit(2);  // returned: the call did not fail
  }
  ::close(fds[1]);
  char buffer[512];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof buffer)) > 0;)
    message.append(buffer, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
}

}  // namespace

int main() {
  const auto status_cases = kiip::test::statusCases();
  KIIP_NOEXC_CHECK(status_cases.size() >= 30u, "statusCases", "only %zu cases",
                   status_cases.size());
  for (const kiip::test::StatusCase& c : status_cases) {
    const kiip::Status status = c.run();  // an abort here ends the test with a signal
    const std::string reason(status.reason());
    KIIP_NOEXC_CHECK(!status.isOk(), c.name, "Ok (%s)", reason.c_str());
    KIIP_NOEXC_CHECK(reason.find(c.expected) != std::string::npos, c.name, "'%s' lacks '%s'",
                     reason.c_str(), c.expected);
  }

  for (const kiip::test::StatusCase& c : kiip::test::okCases()) {
    const kiip::Status status = c.run();
    const std::string reason(status.reason());
    KIIP_NOEXC_CHECK(status.isOk(), c.name, "refused: %s", reason.c_str());
  }

  const auto fail_cases = kiip::test::failCases();
  KIIP_NOEXC_CHECK(fail_cases.size() >= 15u, "failCases", "only %zu cases", fail_cases.size());
  for (const kiip::test::FailCase& c : fail_cases) {
    std::string message;
    const int code = runInChild(c.run, message);
    KIIP_NOEXC_CHECK(code == 0, c.name,
                     "the child %s (code %d) instead of calling the fail handler",
                     code == 2 ? "returned normally" : "ended otherwise", code);
    KIIP_NOEXC_CHECK(message.find(c.expected) != std::string::npos, c.name, "'%s' lacks '%s'",
                     message.c_str(), c.expected);
  }

  // The loaders: the try* form returns the Status here, in this process; the throwing form,
  // in a child, reaches the fail handler with the same message.
  const auto loader_cases = kiip::test::loaderCases();
  KIIP_NOEXC_CHECK(loader_cases.size() >= 25u, "loaderCases", "only %zu cases",
                   loader_cases.size());
  for (const kiip::test::LoaderCase& c : loader_cases) {
    const kiip::Status status = c.tryRun();  // an abort here ends the test with a signal
    const std::string reason(status.reason());
    KIIP_NOEXC_CHECK(!status.isOk(), c.name, "Ok (%s)", reason.c_str());
    KIIP_NOEXC_CHECK(status.code() == c.code, c.name, "code '%s', expected '%s'",
                     std::string(kiip::toString(status.code())).c_str(),
                     std::string(kiip::toString(c.code)).c_str());
    KIIP_NOEXC_CHECK(reason.find(c.expected) != std::string::npos, c.name, "'%s' lacks '%s'",
                     reason.c_str(), c.expected);
    std::string message;
    const int code = runInChild(c.run, message);
    KIIP_NOEXC_CHECK(code == 0, c.name,
                     "the throwing form's child %s (code %d) instead of calling the fail handler",
                     code == 2 ? "returned normally" : "ended otherwise", code);
    KIIP_NOEXC_CHECK(kiip::test::sameMessage(status, message), c.name,
                     "the handler got '%s', the Status holds '%s'", message.c_str(), reason.c_str());
  }

  std::printf("kiip_test_no_exceptions: %d checks, %d failed (%zu status cases, %zu fail cases, "
              "%zu loader cases)\n",
              checks, failures, status_cases.size(), fail_cases.size(), loader_cases.size());
  return failures == 0 ? 0 : 1;
}
