-- orrery.settings.atmosphere_method, multiple_scattering and multiple_scattering_shape are
-- live: the next frame is drawn with them (issue 13), and bad values are clear errors.
orrery.planet("earth")
orrery.camera{lat_deg = 45, lon_deg = 7, alt_m = 1500, heading_deg = 90, pitch_deg = 5}
orrery.sun{zenith_deg = 80, azimuth_deg = 100}
expect_true(orrery.settings.atmosphere_method == "lut", "the lut method is the default")
local function has_pass(name)
  for _, p in ipairs(orrery.stats().passes_run) do if p == name then return true end end
  return false
end
orrery.settings.atmosphere_method = "tables"
orrery.render{32, 24}
expect_true(not has_pass("sky_view"), "the tables method draws no sky-view table")
expect_true(has_pass("sky") and not has_pass("shade"), "and lights the planet in its pass, the sky in the sky pass")
orrery.settings.atmosphere_method = "lut"
orrery.render{32, 24}
expect_true(has_pass("shade") and has_pass("aerial_perspective"), "lut shades once per pixel through the aerial perspective")
expect_true(has_pass("sky_view"), "the lut method draws its sky-view table")
expect_true((orrery.stats().counters["render.multiple_scattering_builds"] or 0) == 1, "and builds the multiple-scattering table")
orrery.render{32, 24}
expect_true(not has_pass("sky_view"), "nothing moved: the sky view is current")
orrery.settings.multiple_scattering = false
orrery.render{32, 24}
expect_true(orrery.settings.multiple_scattering == false, "multiple scattering off")
orrery.settings.multiple_scattering = true
-- The multiple scattering's second-order shape is live too: switching it redraws the
-- per-frame tables (no table is recomputed) and the stats name it.
local function effects() return orrery.stats().pass_reasons.effects end
orrery.render{32, 24}
expect_true(orrery.settings.multiple_scattering_shape == true, "the shape is on by default")
expect_true(effects():find("multiple_scattering_shape") ~= nil, "and named in the frame's effects")
orrery.settings.multiple_scattering_shape = false
orrery.render{32, 24}
expect_true(has_pass("sky_view"), "switching the shape redraws the sky-view table")
expect_true(effects():find("multiple_scattering_shape") == nil, "the isotropic closure: no shape in the effects")
expect_true(orrery.stats().pass_reasons.shade:find("shape compiled out") ~= nil, "and its lookup compiled out")
orrery.settings.multiple_scattering_shape = true
orrery.render{32, 24}
expect_true(has_pass("sky_view") and effects():find("multiple_scattering_shape") ~= nil, "and back")
expect_error(function() orrery.settings.atmosphere_method = "lutt" end,
             "settings.atmosphere_method = \"lutt\" is not one of lut, tables, raymarch-fragment, raymarch-vertex, none")
orrery.settings.atmosphere_method = "none"
expect_error(function() orrery.settings.multiple_scattering = true end,
             "the none method has single scattering only")
orrery.settings.atmosphere_method = "tables"
