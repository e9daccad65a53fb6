// Inbox: the newest matching message, waiting with a deadline and a stop predicate; bounded.
#include "erfinv_stage/ros/inbox.hpp"

#include <gtest/gtest.h>

#include <boost/make_shared.hpp>

#include <atomic>
#include <thread>

namespace erfinv_stage {
namespace {

struct Msg {
  int id = 0;
  int value = 0;
};

boost::shared_ptr<const Msg> msg(int id, int value = 0) { return boost::make_shared<Msg>(Msg{id, value}); }

TEST(Inbox, NewestMatchingMessageWins) {
  Inbox<Msg> in;
  in.push(msg(1, 10));
  in.push(msg(2, 20));
  in.push(msg(1, 11));
  const auto got = in.wait_for([](const Msg& m) { return m.id == 1; }, 0.0, [] { return false; });
  ASSERT_TRUE(got);
  EXPECT_EQ(got->value, 11);
}

TEST(Inbox, KeepsOnlyTheNewestCapacity) {
  Inbox<Msg> in(3);
  for (int i = 0; i < 10; ++i) in.push(msg(i));
  EXPECT_EQ(in.size(), 3u);
  EXPECT_FALSE(in.wait_for([](const Msg& m) { return m.id == 6; }, 0.0, [] { return false; }));
  EXPECT_TRUE(in.wait_for([](const Msg& m) { return m.id == 7; }, 0.0, [] { return false; }));
  in.clear();
  EXPECT_EQ(in.size(), 0u);
}

TEST(Inbox, WaitsForAMessagePushedLater) {
  Inbox<Msg> in;
  std::thread later([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    in.push(msg(5, 50));
  });
  const auto got = in.wait_for([](const Msg& m) { return m.id == 5; }, 10.0, [] { return false; });
  later.join();
  ASSERT_TRUE(got);
  EXPECT_EQ(got->value, 50);
}

TEST(Inbox, GivesUpAtTheDeadlineOrWhenStopped) {
  Inbox<Msg> in;
  in.push(msg(1));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(in.wait_for([](const Msg& m) { return m.id == 2; }, 0.05, [] { return false; }));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(50));
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    stop = true;
  });
  EXPECT_FALSE(in.wait_for([](const Msg& m) { return m.id == 2; }, 600.0, [&] { return stop.load(); }));
  stopper.join();
}

}  // namespace
}  // namespace erfinv_stage
