// Operator commands between the link's thread and the control loop.
#include "drone_app/command_latch.hpp"

#include <gtest/gtest.h>

namespace alight::drone_app {
namespace {

using protocol::CommandKind;

TEST(CommandLatch, CommandsWaitForTheLoopOnceAndEveryOneIsAnswered) {
  CommandLatch latch;
  const auto ack = latch.accept({11, CommandKind::kStartMission, ""});
  EXPECT_EQ(ack.command_id, 11u);
  EXPECT_EQ(ack.kind, CommandKind::kStartMission);
  EXPECT_TRUE(ack.accepted);
  EXPECT_EQ(ack.reason, "queued for the mission");
  latch.accept({12, CommandKind::kLand, ""});
  const auto taken = latch.take();
  EXPECT_TRUE(taken.start);
  EXPECT_TRUE(taken.land);
  EXPECT_FALSE(taken.abort);
  const auto again = latch.take();
  EXPECT_FALSE(again.start || again.land || again.abort) << "taken once";
  EXPECT_FALSE(latch.killed());
}

TEST(CommandLatch, AfterAKillNothingElseIsAcceptedAndTheOperatorIsToldWhy) {
  CommandLatch latch;
  const auto kill = latch.accept({1, CommandKind::kKill, ""});
  EXPECT_TRUE(kill.accepted);
  EXPECT_EQ(kill.reason, "motors stopped");
  EXPECT_TRUE(latch.killed());
  for (const auto kind : {CommandKind::kStartMission, CommandKind::kLand, CommandKind::kAbort}) {
    const auto ack = latch.accept({2, kind, ""});
    EXPECT_FALSE(ack.accepted);
    EXPECT_EQ(ack.reason, "the motors were killed: restart drone_app to fly again");
  }
  const auto taken = latch.take();
  EXPECT_FALSE(taken.start || taken.land || taken.abort);
  EXPECT_TRUE(latch.accept({3, CommandKind::kKill, ""}).accepted) << "a repeated kill is answered as the first";
  EXPECT_TRUE(latch.killed());
}

// A start the drone cannot fly now is refused with the reason, not acknowledged and then
// dropped by the mission; the other commands do not depend on it.
TEST(CommandLatch, AStartTheDroneCannotFlyIsRefusedSayingWhy) {
  CommandLatch latch;
  const auto ack =
      latch.accept({5, CommandKind::kStartMission, ""}, "no fresh mocap pose of the drone");
  EXPECT_FALSE(ack.accepted);
  EXPECT_EQ(ack.reason, "cannot start: no fresh mocap pose of the drone");
  EXPECT_TRUE(
      latch.accept({6, CommandKind::kAbort, ""}, "no fresh mocap pose of the drone").accepted);
  const auto taken = latch.take();
  EXPECT_FALSE(taken.start);
  EXPECT_TRUE(taken.abort);
  EXPECT_TRUE(latch.accept({7, CommandKind::kStartMission, ""}, "").accepted);
  EXPECT_TRUE(latch.take().start);
}

}  // namespace
}  // namespace alight::drone_app
