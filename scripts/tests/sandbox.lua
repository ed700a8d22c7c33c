-- The sandbox: only base, table, string, math, utf8, coroutine.
expect_true(io == nil and os == nil and package == nil and debug == nil and require == nil, "no io, os, package, debug")
expect_true(dofile == nil and loadfile == nil, "no dofile, loadfile")
expect_true(string and table and math and utf8 and coroutine, "the allowed libraries are there")
local f = load("return 1 + 2")
expect_true(f and f() == 3, "load accepts text")
local bin = string.dump(function() return 1 end)
local g, err = load(bin, "bin", "b")
expect_true(g == nil and tostring(err):find("binary", 1, true), "load refuses binary chunks")
-- Writes go only into the output directory.
orrery.planet("earth")
orrery.camera{alt_m = 1e7}
expect_error(function() orrery.render{8, 8, out = "/tmp/orrery_sandbox_escape.png"} end, "outside the output directory")
expect_error(function() orrery.render{8, 8, out = "../escape.png"} end, "outside the output directory")
