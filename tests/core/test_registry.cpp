#include "orrery/core/registry.h"

#include <gtest/gtest.h>

using namespace orrery;

namespace {
struct Position {
  double x = 0;
};
struct Name {
  std::string s;
};
}  // namespace

TEST(Registry, CreateDestroyAndGenerations) {
  Registry r;
  Entity a = r.create();
  EXPECT_TRUE(r.alive(a));
  r.destroy(a);
  EXPECT_FALSE(r.alive(a));
  Entity b = r.create();  // reuses the slot with a new generation
  EXPECT_EQ(a.index, b.index);
  EXPECT_NE(a.generation, b.generation);
  EXPECT_FALSE(r.alive(a));
  EXPECT_TRUE(r.alive(b));
}

TEST(Registry, StaleHandleFailsLoudly) {
  Registry r;
  Entity a = r.create();
  r.emplace<Position>(a, {1.0});
  r.destroy(a);
  Entity b = r.create();
  r.emplace<Position>(b, {2.0});
  EXPECT_THROW((void)r.get<Position>(a), ContractError);
  EXPECT_THROW(r.patch<Position>(a, [](Position& p) { p.x = 5; }), ContractError);
  EXPECT_THROW(r.destroy(a), ContractError);
  EXPECT_EQ(r.try_get<Position>(a), nullptr);
  EXPECT_EQ(r.get<Position>(b).x, 2.0);  // the new entity was not aliased
  EXPECT_THROW((void)r.get<Position>(null_entity), ContractError);
}

TEST(Registry, EmplaceGetTryGetRemove) {
  Registry r;
  Entity e = r.create();
  EXPECT_EQ(r.try_get<Position>(e), nullptr);
  EXPECT_THROW((void)r.get<Position>(e), ContractError);
  r.emplace<Position>(e, {3.0});
  EXPECT_THROW(r.emplace<Position>(e, {4.0}), ContractError);
  EXPECT_EQ(r.get<Position>(e).x, 3.0);
  r.emplace<Name>(e, {"earth"});
  EXPECT_EQ(r.count<Name>(), 1u);
  r.remove<Name>(e);
  EXPECT_FALSE(r.has<Name>(e));
  EXPECT_EQ(r.count<Name>(), 0u);
}

TEST(Registry, WritesStampChangeTicks) {
  Registry r;
  Entity e = r.create();
  r.emplace<Position>(e, {0.0});
  Tick t0 = r.tick();
  EXPECT_EQ(r.changed_tick<Position>(e), t0);
  Tick seen = r.tick();
  r.advance_tick();
  EXPECT_FALSE(r.changed_since<Position>(e, seen));
  r.patch<Position>(e, [](Position& p) { p.x = 1; });
  EXPECT_TRUE(r.changed_since<Position>(e, seen));
  EXPECT_TRUE(r.any_changed_since<Position>(seen));
  EXPECT_FALSE(r.any_changed_since<Name>(seen));
}

TEST(Registry, EachVisitsLiveEntities) {
  Registry r;
  Entity a = r.create(), b = r.create(), c = r.create();
  r.emplace<Position>(a, {1});
  r.emplace<Position>(b, {2});
  r.emplace<Position>(c, {3});
  r.destroy(b);
  double sum = 0;
  r.each<Position>([&](Entity, const Position& p) { sum += p.x; });
  EXPECT_EQ(sum, 4.0);
  EXPECT_EQ(r.entities_with<Position>().size(), 2u);
}
