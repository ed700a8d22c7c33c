#include "orrery/core/schedule.h"

#include <gtest/gtest.h>

#include "orrery/core/engine.h"

using namespace orrery;

namespace {
struct Input {
  int value = 0;
};
}  // namespace

// A system that runs only when its input changed since its last run.
TEST(Schedule, SkipsWhenInputsUnchanged) {
  Engine engine;
  Entity e = engine.registry().create();
  engine.registry().emplace<Input>(e, {1});
  int runs = 0;
  engine.schedule().add(
      "consumer",
      [](const SystemContext& ctx) {
        return ctx.engine.registry().any_changed_since<Input>(ctx.last_run) ? std::string()
                                                                             : "input unchanged";
      },
      [&](SystemContext&) { ++runs; });

  const FrameStats& s1 = engine.update(0.1);
  EXPECT_TRUE(s1.ran("consumer"));
  EXPECT_EQ(runs, 1);
  const FrameStats& s2 = engine.update(0.1);
  EXPECT_TRUE(s2.skipped("consumer"));
  EXPECT_EQ(s2.skip_reasons.at("consumer"), "input unchanged");
  EXPECT_EQ(runs, 1);
  // A write between frames (host or script) makes it run again, exactly once.
  engine.registry().patch<Input>(e, [](Input& i) { i.value = 2; });
  EXPECT_TRUE(engine.update(0.1).ran("consumer"));
  EXPECT_TRUE(engine.update(0.1).skipped("consumer"));
  EXPECT_EQ(runs, 2);
}

// A producer's writes in a frame trigger a later consumer in the same frame, and the
// producer's own writes do not retrigger the producer.
TEST(Schedule, OrderAndSelfWrites) {
  Engine engine;
  Entity e = engine.registry().create();
  engine.registry().emplace<Input>(e, {0});
  std::vector<std::string> order;
  int producer_runs = 0;
  engine.schedule().add(
      "producer",
      [&](const SystemContext& ctx) {
        return producer_runs == 0 || ctx.engine.registry().any_changed_since<Input>(ctx.last_run)
                   ? std::string()
                   : "nothing to do";
      },
      [&](SystemContext& ctx) {
        ++producer_runs;
        order.push_back("producer");
        ctx.engine.registry().patch<Input>(e, [](Input& i) { ++i.value; });
      });
  engine.schedule().add(
      "consumer",
      [](const SystemContext& ctx) {
        return ctx.engine.registry().any_changed_since<Input>(ctx.last_run) ? std::string() : "unchanged";
      },
      [&](SystemContext&) { order.push_back("consumer"); });
  engine.update(0);
  EXPECT_EQ(order, (std::vector<std::string>{"producer", "consumer"}));
  order.clear();
  const FrameStats& s = engine.update(0);
  EXPECT_TRUE(s.skipped("producer"));
  EXPECT_TRUE(s.skipped("consumer"));
  EXPECT_TRUE(order.empty());
}

TEST(Schedule, InvalidateForcesOneRunAndNamesAreUnique) {
  Engine engine;
  int runs = 0;
  engine.schedule().add("s", [](const SystemContext&) { return std::string("never"); },
                        [&](SystemContext&) { ++runs; });
  EXPECT_THROW(engine.schedule().add("s", nullptr, nullptr), ContractError);
  engine.update(0);
  EXPECT_EQ(runs, 0);
  engine.schedule().invalidate("s");
  engine.update(0);
  engine.update(0);
  EXPECT_EQ(runs, 1);
}

TEST(Schedule, AddBeforeInsertsInOrder) {
  Engine engine;
  engine.schedule().add("b", nullptr, [](SystemContext&) {});
  engine.schedule().add_before("b", "a", nullptr, [](SystemContext&) {});
  EXPECT_EQ(engine.schedule().names(), (std::vector<std::string>{"a", "b"}));
  EXPECT_THROW(engine.schedule().add_before("zzz", "c", nullptr, nullptr), ContractError);
}
