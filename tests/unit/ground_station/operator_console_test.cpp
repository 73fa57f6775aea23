// The operator's console as pure steps (keys, drones, acknowledgements, status lines), and its
// terminal edges on a pseudo-terminal and a file.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <spdlog/sinks/ostream_sink.h>
#include <termios.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <sstream>

#include "ground_station/operator_console.hpp"
#include "ground_station/terminal.hpp"

namespace alight::ground_station {
namespace {

using protocol::CommandKind;
constexpr int64_t kMs = 1'000'000;

protocol::CommandAck ack_of(const protocol::Command& c, bool accepted, const std::string& reason) {
  return protocol::CommandAck{c.command_id, c.kind, accepted, reason};
}

TEST(OperatorConsole, WithNoDroneAKeySaysSoAndSendsNothing) {
  OperatorConsole c;
  EXPECT_FALSE(c.key('s', 0).send);
  EXPECT_EQ(c.feedback(), "no drone connected: start not sent");
  EXPECT_FALSE(c.key('k', 0).send);
  EXPECT_FALSE(c.key('k', 1).send);
  EXPECT_EQ(c.feedback(), "no drone connected: kill not sent");
  EXPECT_TRUE(c.key('q', 2).quit) << "nothing to lose: one q quits";
}

TEST(OperatorConsole, SingleKeysCommandTheDroneAndTheAnswerIsShown) {
  OperatorConsole c;
  c.drone_connected(7, "ardrone2-01");
  for (const auto& [key, kind] : {std::pair{'s', CommandKind::kStartMission}, std::pair{'l', CommandKind::kLand},
                                 std::pair{'A', CommandKind::kAbort}}) {
    const auto r = c.key(key, 10 * kMs);
    ASSERT_TRUE(r.send) << key;
    EXPECT_EQ(r.send->session, 7u);
    EXPECT_EQ(r.send->command.kind, kind);
    EXPECT_EQ(r.send->command.drone_id, "ardrone2-01");
    EXPECT_TRUE(OperatorConsole::ours(r.send->command.command_id));
    EXPECT_TRUE(c.acknowledged(r.send->session, ack_of(r.send->command, true, "queued for the mission"), 13 * kMs));
    EXPECT_EQ(c.feedback(), std::string("drone ardrone2-01: ") + command_word(kind) + " accepted: queued for the mission (3 ms)");
  }
  // Another console's acknowledgement is not ours to show.
  EXPECT_FALSE(c.acknowledged(1, protocol::CommandAck{12345, CommandKind::kLand, true, ""}, 0));
  // A key that is no command says so.
  EXPECT_FALSE(c.key('x', 0).send);
  EXPECT_EQ(c.feedback(), "key 'x' does nothing");
}

TEST(OperatorConsole, AKillNeedsTwoPressesWithinASecondAndIsResentUntilAcknowledged) {
  OperatorConsole c;
  c.drone_connected(1, "d1");
  EXPECT_FALSE(c.key('k', 0).send);
  EXPECT_EQ(c.feedback(), "KILL drone d1's motors? press k again within 1 s");
  EXPECT_FALSE(c.key('k', 1001 * kMs).send) << "too late: this press only asks again";
  EXPECT_FALSE(c.key('x', 1002 * kMs).send);
  EXPECT_FALSE(c.key('k', 1003 * kMs).send) << "another key in between cancels the first k";
  EXPECT_EQ(c.feedback(), "KILL drone d1's motors? press k again within 1 s");
  const auto r = c.key('k', 1500 * kMs);
  ASSERT_TRUE(r.send);
  EXPECT_EQ(r.send->command.kind, CommandKind::kKill);
  // Unacknowledged: again every 100 ms, the same command id.
  EXPECT_TRUE(c.tick(1550 * kMs).empty());
  const auto again = c.tick(1600 * kMs);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].command.command_id, r.send->command.command_id);
  EXPECT_EQ(c.tick(1700 * kMs).size(), 1u);
  EXPECT_TRUE(c.acknowledged(r.send->session, ack_of(r.send->command, true, "motors stopped"), 1720 * kMs));
  EXPECT_EQ(c.feedback(), "drone d1: kill accepted: motors stopped (220 ms, sent 3 times)");
  EXPECT_TRUE(c.tick(1900 * kMs).empty());
  EXPECT_TRUE(c.acknowledged(r.send->session, ack_of(r.send->command, true, "motors stopped"), 1950 * kMs)) << "a late second answer is ours too";
}

// Another peer that answers for the drone (it can read the command id off nothing, but it
// may guess): its "accepted" neither ends the kill's resends nor reaches the operator.
TEST(OperatorConsole, AnAnswerFromAnotherSessionThanTheDronesIsDropped) {
  OperatorConsole c;
  c.drone_connected(1, "d1");
  c.drone_connected(2, "d2");
  c.key('k', 0);
  const auto r = c.key('k', 10 * kMs);
  ASSERT_TRUE(r.send);
  ASSERT_EQ(r.send->session, 1u);
  EXPECT_TRUE(c.acknowledged(2, ack_of(r.send->command, true, "motors stopped"), 20 * kMs));
  EXPECT_EQ(c.stray_acks(), 1u);
  EXPECT_EQ(c.feedback(), "drone d1: kill sent");
  EXPECT_EQ(c.tick(120 * kMs).size(), 1u) << "still resent";
  EXPECT_TRUE(c.acknowledged(1, ack_of(r.send->command, true, "motors stopped"), 130 * kMs));
  EXPECT_NE(c.feedback().find("kill accepted"), std::string::npos);
  EXPECT_TRUE(c.tick(300 * kMs).empty());
}

TEST(OperatorConsole, AnUnansweredCommandIsReportedAndALostDroneTakesItsPendingKillWithIt) {
  OperatorConsole c;
  c.drone_connected(1, "d1");
  ASSERT_TRUE(c.key('l', 0).send);
  EXPECT_TRUE(c.tick(2999 * kMs).empty());
  c.tick(3000 * kMs);
  EXPECT_EQ(c.feedback(), "drone d1: no answer to land in 3 s");
  c.key('k', 4000 * kMs);
  ASSERT_TRUE(c.key('k', 4100 * kMs).send);
  c.drone_lost(1, "peer timed out");
  EXPECT_EQ(c.feedback(), "drone d1 lost: peer timed out; its kill was never acknowledged");
  EXPECT_TRUE(c.tick(5000 * kMs).empty());
  EXPECT_FALSE(c.selected());
}

TEST(OperatorConsole, WithSeveralDronesTheKeysActOnTheOneNamedAndTabOrADigitChangesIt) {
  OperatorConsole c;
  c.drone_connected(3, "alpha");
  c.drone_connected(5, "bravo");
  EXPECT_EQ(c.selected(), 3u) << "the first to connect";
  EXPECT_NE(c.legend().find("| on drone alpha"), std::string::npos);
  EXPECT_NE(c.legend().find("tab/1-9 drone"), std::string::npos);
  c.key('\t', 0);
  EXPECT_EQ(c.selected(), 5u);
  EXPECT_EQ(c.feedback(), "keys act on drone bravo");
  c.key('n', 0);
  EXPECT_EQ(c.selected(), 3u) << "round again";
  c.key('2', 0);
  EXPECT_EQ(c.selected(), 5u);
  c.key('3', 0);
  EXPECT_EQ(c.feedback(), "no drone 3 (2 connected)");
  EXPECT_EQ(c.key('l', 0).send->session, 5u);
  // The kill goes to the drone named when it was asked for, and the lines mark it.
  c.key('k', 0);
  const auto lines = c.drone_lines(0);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("alpha  ", 0), 0u);
  EXPECT_EQ(lines[1].rfind("> bravo  ", 0), 0u);
  const auto r = c.key('k', 10 * kMs);
  ASSERT_TRUE(r.send);
  EXPECT_EQ(r.send->session, 5u);
  EXPECT_EQ(r.send->command.drone_id, "bravo");
  c.drone_lost(5, "peer closed the connection");
  EXPECT_EQ(c.selected(), 3u) << "the keys move to a drone still there";
}

TEST(OperatorConsole, QuitAsksAgainWhileADroneIsConnected) {
  OperatorConsole c;
  c.drone_connected(1, "d1");
  EXPECT_FALSE(c.key('q', 0).quit);
  EXPECT_NE(c.feedback().find("press q again"), std::string::npos);
  EXPECT_TRUE(c.key('q', 500 * kMs).quit);
  EXPECT_FALSE(c.key('q', 10'000 * kMs).quit) << "a new first press";
  EXPECT_FALSE(c.key('q', 12'500 * kMs).quit) << "too late: asks again";
}

TEST(OperatorConsole, TheDroneLineShowsPhaseReasonBatteryLoopAndLinkAndSaysWhenTelemetryIsOld) {
  OperatorConsole c;
  c.drone_connected(1, "ardrone2-01");
  EXPECT_EQ(c.drone_lines(0)[0], "ardrone2-01  no telemetry yet | link 0 fps, rtt 0.0 ms, UNSIGNED");
  protocol::Telemetry t;
  t.phase_name = "Descend";
  t.last_transition = "aligned: descending";
  t.battery_v = 11.42f;
  t.battery_fraction = 0.15f;
  t.loop_rate_hz = 199.7f;
  t.loop_jitter_p99_us = 41;
  t.loop_overruns = 2;
  c.telemetry(1, t, 0);
  c.link(1, {30, 2.34, 5, true});
  EXPECT_EQ(c.drone_lines(1000 * kMs)[0],
            "ardrone2-01  Descend (aligned: descending) | battery 11.42 V 15% LOW | loop 200 Hz p99 41 us, 2 overruns | "
            "link 30 fps, rtt 2.3 ms, signed, 5 rejected");
  EXPECT_NE(c.drone_lines(4000 * kMs)[0].find("| TELEMETRY 4 s OLD"), std::string::npos);
}

TEST(CommandWords, RoundTrip) {
  for (const auto k : {CommandKind::kStartMission, CommandKind::kLand, CommandKind::kAbort, CommandKind::kKill}) {
    EXPECT_EQ(parse_command_word(command_word(k)), k);
  }
  EXPECT_FALSE(parse_command_word("takeoff"));
}

// The block stays below the log: each log line erases it, is written, and the block comes back.
TEST(StatusArea, KeepsItsLinesBelowTheLogAndCutsThemToTheWidth) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  std::ostringstream log_text;
  auto inner = std::make_shared<spdlog::sinks::ostream_sink_st>(log_text);
  StatusArea area(inner, out, "status: ");
  area.set_pattern("%v");
  area.set_lines({"one", std::string(300, 'x'), "legend"});
  area.set_lines({"one", std::string(300, 'x'), "legend"});  // unchanged: not drawn again
  area.log(spdlog::details::log_msg("test", spdlog::level::info, "status: shown in the block already"));
  area.log(spdlog::details::log_msg("test", spdlog::level::info, "hello"));
  area.clear();
  std::fflush(out);
  std::rewind(out);
  std::string written;
  for (int ch; (ch = std::fgetc(out)) != EOF;) written += static_cast<char>(ch);
  std::fclose(out);
  EXPECT_EQ(log_text.str(), "hello\n");
  const std::string block = "one\n" + std::string(119, 'x') + "\n\033[7mlegend\033[0m\n";
  EXPECT_EQ(written, block + "\033[3A\r\033[J" + block + "\033[3A\r\033[J");
}

TEST(KeyTerminal, TakesKeysWithoutEchoAndGivesTheSettingsBack) {
  int master = -1, slave = -1;
  ASSERT_EQ(::openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  termios before{};
  ASSERT_EQ(::tcgetattr(slave, &before), 0);
  ASSERT_TRUE(before.c_lflag & ICANON);
  {
    const auto keys = KeyTerminal::open(slave);
    ASSERT_NE(keys, nullptr);
    termios now{};
    ASSERT_EQ(::tcgetattr(slave, &now), 0);
    EXPECT_FALSE(now.c_lflag & ICANON);
    EXPECT_FALSE(now.c_lflag & ECHO);
    EXPECT_TRUE(now.c_lflag & ISIG) << "Ctrl-C must still stop the server";
    EXPECT_EQ(now.c_cc[VSUSP], _POSIX_VDISABLE) << "Ctrl-Z must not suspend it";
    ASSERT_EQ(::write(master, "k", 1), 1);
    char c = 0;
    EXPECT_EQ(::read(slave, &c, 1), 1) << "a key arrives without Enter";
    EXPECT_EQ(c, 'k');
  }
  termios after{};
  ASSERT_EQ(::tcgetattr(slave, &after), 0);
  EXPECT_EQ(after.c_lflag, before.c_lflag);
  EXPECT_EQ(after.c_cc[VSUSP], before.c_cc[VSUSP]);
  ::close(master);
  ::close(slave);
  const int not_a_terminal = ::open("/dev/null", O_RDONLY);
  EXPECT_EQ(KeyTerminal::open(not_a_terminal), nullptr);
  ::close(not_a_terminal);
}

// `ground_station &` from a shell: a process of a background group of the terminal's session must
// leave the terminal alone (changing it or reading it would stop the server).
TEST(KeyTerminal, StaysOffInTheBackgroundOfItsTerminal) {
  int master = -1, slave = -1;
  ASSERT_EQ(::openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  const pid_t shell = ::fork();
  ASSERT_GE(shell, 0);
  if (shell == 0) {
    // The "shell": its own session with the terminal, its group in the foreground.
    if (::setsid() < 0 || ::ioctl(slave, TIOCSCTTY, 0) != 0) ::_exit(10);
    const pid_t job = ::fork();
    if (job == 0) {
      ::setpgid(0, 0);  // a job of its own, not the foreground one
      std::signal(SIGTTOU, SIG_IGN);  // so that a wrong answer shows as one, not as a stopped test
      const bool off_foreground = ::tcgetpgrp(slave) != ::getpgrp();
      const auto keys = KeyTerminal::open(slave);
      ::_exit(!off_foreground ? 11 : keys ? 12 : 0);
    }
    int status = 0;
    ::waitpid(job, &status, 0);
    ::_exit(WIFEXITED(status) ? WEXITSTATUS(status) : 13);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(shell, &status, 0), shell);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10: no session, 11: the job was in the foreground, 12: it took the terminal";
  ::close(master);
  ::close(slave);
}

}  // namespace
}  // namespace alight::ground_station
