#include <gtest/gtest.h>

#include "ground_station/drone_sessions.hpp"

namespace alight::ground_station {
namespace {

using protocol::CommandAck;
using protocol::CommandKind;

DroneSessions::Send routed(DroneSessions& d, protocol::SessionId console, const protocol::Command& c) {
  auto r = d.route(console, c);
  EXPECT_TRUE(std::holds_alternative<DroneSessions::Send>(r)) << std::get<CommandAck>(r).reason;
  return std::get<DroneSessions::Send>(r);
}

TEST(DroneSessions, ADroneThatConnectsAgainReplacesItsOldSession) {
  DroneSessions d(7);
  EXPECT_FALSE(d.drone_ready(1, "d1"));
  EXPECT_EQ(d.drone_ready(5, "d1"), 1u);  // the caller closes session 1
  d.lost(1);
  ASSERT_EQ(d.drones().size(), 1u);
  EXPECT_EQ(d.drones().begin()->first, 5u);
  d.console_ready(9);
  EXPECT_EQ(routed(d, 9, {1, CommandKind::kKill, "d1"}).to, 5u);
}

TEST(DroneSessions, CommandsGoUnderTheStationsIdsAndAnswersOnlyFromTheirDrone) {
  DroneSessions d(0x1234);
  d.drone_ready(1, "d1");
  d.drone_ready(2, "d2");
  d.console_ready(9);
  const auto refused = d.route(9, {77, CommandKind::kKill, ""});
  ASSERT_TRUE(std::holds_alternative<CommandAck>(refused));
  EXPECT_EQ(std::get<CommandAck>(refused).reason, "several drones are connected: name one with --drone");
  EXPECT_EQ(std::get<CommandAck>(d.route(9, {78, CommandKind::kKill, "d3"})).reason, "no drone 'd3' is connected");

  const auto s = routed(d, 9, {77, CommandKind::kKill, "d1"});
  EXPECT_EQ(s.to, 1u);
  EXPECT_EQ(s.command.command_id, 0x1234u);
  EXPECT_NE(s.command.command_id, 77u);
  // d2, or anyone else, answering that id: dropped, and the command still pending.
  EXPECT_FALSE(d.acknowledged(2, {s.command.command_id, CommandKind::kKill, true, "motors stopped"}));
  EXPECT_FALSE(d.acknowledged(9, {s.command.command_id, CommandKind::kKill, true, "motors stopped"}));
  EXPECT_FALSE(d.acknowledged(1, {77, CommandKind::kKill, true, "the console's own id"}));
  EXPECT_EQ(d.stray_acks(), 3u);
  const auto f = d.acknowledged(1, {s.command.command_id, CommandKind::kKill, true, "motors stopped"});
  ASSERT_TRUE(f);
  EXPECT_EQ(f->to, 9u);
  EXPECT_EQ(f->ack.command_id, 77u);  // under the console's id again
  EXPECT_FALSE(d.acknowledged(1, {s.command.command_id, CommandKind::kKill, true, "again"})) << "answered once";
  EXPECT_EQ(d.pending(), 0u);
}

TEST(DroneSessions, ALostDroneTakesItsPendingCommandsWithItAndTheirConsolesAreTold) {
  DroneSessions d(1);
  d.drone_ready(1, "d1");
  d.console_ready(9);
  const auto s = routed(d, 9, {5, CommandKind::kLand, ""});
  const auto told = d.lost(1);
  ASSERT_EQ(told.size(), 1u);
  EXPECT_EQ(told[0].to, 9u);
  EXPECT_EQ(told[0].ack.command_id, 5u);
  EXPECT_FALSE(told[0].ack.accepted);
  EXPECT_EQ(d.pending(), 0u);
  EXPECT_FALSE(d.acknowledged(1, {s.command.command_id, CommandKind::kLand, true, ""}));
  // A console that goes takes its pending commands too.
  d.drone_ready(2, "d2");
  routed(d, 9, {6, CommandKind::kLand, ""});
  EXPECT_TRUE(d.lost(9).empty());
  EXPECT_EQ(d.pending(), 0u);
}

}  // namespace
}  // namespace alight::ground_station
