#include "server/drain_gate.h"

#include <optional>
#include <thread>

#include "core/common/stop_token.h"
#include "gtest/gtest.h"

namespace graspd::server {
namespace {

TEST(DrainGateTest, RefusesNewCallsOnceDrainingAndWaitsForTheOthers) {
  DrainGate gate;
  std::optional<CallTicket> running;
  running.emplace(gate);
  ASSERT_TRUE(running->admitted());
  EXPECT_EQ(gate.in_flight(), 1);

  gate.StartDraining();
  {
    CallTicket late(gate);
    EXPECT_FALSE(late.admitted());
  }
  EXPECT_EQ(gate.in_flight(), 1);  // a refused ticket counts nothing, before or after
  EXPECT_FALSE(gate.WaitUntilIdle(absl::Now() + absl::Milliseconds(20)));

  std::thread finisher([&] {
    absl::SleepFor(absl::Milliseconds(20));
    running.reset();
  });
  EXPECT_TRUE(gate.WaitUntilIdle(absl::Now() + absl::Seconds(30)));
  EXPECT_EQ(gate.in_flight(), 0);
  finisher.join();
}

TEST(DrainGateTest, CutOffStopsTheRegisteredCallsAndTheOnesRegisteredLater) {
  DrainGate gate;
  StopToken running;
  StopToken finished;
  gate.Register(&running);
  gate.Register(&finished);
  gate.Unregister(&finished);
  EXPECT_FALSE(gate.cut_off());

  gate.CutOff();
  EXPECT_TRUE(gate.cut_off());
  EXPECT_TRUE(running.StopRequested());
  EXPECT_FALSE(finished.StopRequested());  // unregistered before the cut-off

  StopToken late;
  gate.Register(&late);  // a call that was queued when the cut-off came
  EXPECT_TRUE(late.StopRequested());
  gate.Unregister(&late);
  gate.Unregister(&running);
}

}  // namespace
}  // namespace graspd::server
