// The script host: sandbox, budget and interruption, output directory.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "orrery/scripting/script_host.h"

using namespace orrery;
using namespace orrery::scripting;

namespace {
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
HostOptions quiet(double budget_s = 30) {
  HostOptions o;
  o.budget_s = budget_s;
  o.print = [](std::string_view) {};
  return o;
}
}  // namespace

TEST(Sandbox, OnlyTheSafeLibraries) {
  Engine engine;
  ScriptHost host(engine, quiet());
  EXPECT_TRUE(host.run_string("assert(io == nil and os == nil and package == nil and debug == nil)").ok);
  EXPECT_TRUE(host.run_string("assert(require == nil and dofile == nil and loadfile == nil)").ok);
  EXPECT_TRUE(host.run_string("assert(string and table and math and utf8 and coroutine)").ok);
  RunResult r = host.run_string("assert(load(string.dump(function() end), 'b', 'b'))");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "binary")) << r.error;
  EXPECT_TRUE(host.run_string("assert(load('return 1')() == 1)").ok);
}

TEST(Sandbox, AllowIoOpensIoAndOs) {
  Engine engine;
  HostOptions o = quiet();
  o.allow_io = true;
  ScriptHost host(engine, o);
  EXPECT_TRUE(host.run_string("assert(io and os)").ok);
}

TEST(Sandbox, WritesStayInTheOutputDirectory) {
  Engine engine;
  HostOptions o = quiet();
  o.out_dir = ::testing::TempDir();
  ScriptHost host(engine, o);
  RunResult r = host.run_string("orrery.render{8, 8, out = '/etc/orrery_test.png'}");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "outside the output directory")) << r.error;
  r = host.run_string("orrery.render{8, 8, out = 'sub/../../x.png'}");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "outside the output directory")) << r.error;
}

TEST(Budget, InstructionBudgetStopsALoop) {
  Engine engine;
  HostOptions o = quiet();
  o.instruction_budget = 1000000;
  ScriptHost host(engine, o);
  RunResult r = host.run_string("while true do end", "@loop.lua");
  ASSERT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "instruction budget")) << r.error;
  EXPECT_TRUE(has(r.error, "loop.lua:1")) << r.error;
  EXPECT_TRUE(host.run_string("x = 1").ok) << "the next run starts with a fresh budget";
}

TEST(Budget, TimeBudgetStopsALoopEvenUnderPcall) {
  Engine engine;
  ScriptHost host(engine, quiet(0.2));
  auto t0 = std::chrono::steady_clock::now();
  RunResult r = host.run_string("while true do pcall(function() while true do end end) end");
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "time budget of 0.2 s")) << r.error;
  EXPECT_LT(s, 5.0);
}

TEST(Budget, BudgetStopsALoopInsideAScenarioTask) {
  Engine engine;
  ScriptHost host(engine, quiet(0.2));
  RunResult r = host.run_string("orrery.spawn(function() wait(0.1) while true do end end)");
  ASSERT_TRUE(r.ok) << r.error;
  r = host.drain_tasks();
  ASSERT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "time budget")) << r.error;
  EXPECT_FALSE(host.has_tasks());
}

TEST(Budget, InterruptFromAnotherThread) {
  Engine engine;
  ScriptHost host(engine, quiet(0));
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    host.interrupt();
  });
  RunResult r = host.run_string("local n = 0 while true do n = n + 1 end");
  t.join();
  ASSERT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "interrupted")) << r.error;
  EXPECT_TRUE(host.run_string("x = 1").ok);
}

TEST(Host, OneStatePerEngineAndNoSharedGlobals) {
  Engine e1, e2;
  ScriptHost a(e1, quiet()), b(e2, quiet());
  ASSERT_TRUE(a.run_string("x = 1; orrery.planet('earth')").ok);
  EXPECT_TRUE(b.run_string("assert(x == nil)").ok);
  EXPECT_TRUE(b.run_string("assert(orrery.planet('earth').name == 'earth')").ok) << "engines are independent";
}

TEST(Host, PrintGoesToTheSink) {
  Engine engine;
  std::string out;
  HostOptions o;
  o.print = [&](std::string_view s) { out.append(s); };
  ScriptHost host(engine, o);
  ASSERT_TRUE(host.run_string("print('hello', 42)").ok);
  EXPECT_EQ(out, "hello\t42\n");
}

TEST(Host, ErrorsCarryFileLineAndTraceback) {
  Engine engine;
  ScriptHost host(engine, quiet());
  RunResult r = host.run_string("local function f() error('bad thing') end\nf()", "@scripts/x.lua");
  ASSERT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "scripts/x.lua:1: bad thing")) << r.error;
  EXPECT_TRUE(has(r.error, "stack traceback")) << r.error;
  EXPECT_TRUE(has(r.error, "scripts/x.lua:2")) << r.error;
}

TEST(Budget, HugeWaitsAndStepLoopsAreStoppedToo) {
  Engine engine;
  ScriptHost host(engine, quiet(0.3));
  RunResult r = host.run_string("wait(1e9)");
  ASSERT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "time budget")) << r.error;
  r = host.run_string("while true do orrery.step(0) end");
  ASSERT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "time budget")) << r.error;
}
