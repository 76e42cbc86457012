// Scene files: defaults, the shipped scenes, --set overrides, and the messages of bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/scene.h"

namespace saltation {
namespace {

const std::string kScenes = std::string(SALTATION_SOURCE_DIR) + "/assets/scenes";

// The message of the SceneError that parsing throws ("" when it does not throw).
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scene(text, "x.toml", overrides);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

// ---- Defaults and shipped scenes ---------------------------------------------------------------

TEST(Scene, EmptyFileGivesTheDefaults) {
  const Scene s = parse_scene("", "scenes/quiet.toml");
  EXPECT_EQ(s.name, "quiet");
  EXPECT_EQ(s.source, "scenes/quiet.toml");
  EXPECT_FALSE(s.wind.enabled);
  EXPECT_FALSE(s.render.enabled);
  EXPECT_EQ(s.grains.count, 500);
  EXPECT_DOUBLE_EQ(s.grains.d_mean, 200e-6);
  EXPECT_EQ(s.grains.floor, Floor::kRough);
  EXPECT_FALSE(s.grains.bed_seed.has_value());
  EXPECT_FALSE(s.contact.restitution.has_value());
  EXPECT_DOUBLE_EQ(s.run.dt_fraction, 1.0 / 20);
  EXPECT_EQ(s.run.seed, 1u);
  EXPECT_DOUBLE_EQ(s.wind.shields, 0.1);
  EXPECT_EQ(s.wind.drag, DragLaw::kCheng);
  EXPECT_FALSE(s.wind.exposure);
  EXPECT_TRUE(s.events.empty());
  EXPECT_TRUE(s.grains.explicit_grains.empty());
  EXPECT_TRUE(s.key_lines.empty());
}

TEST(Scene, MissingTableKeepsItsDefaults) {
  const Scene s = parse_scene("[run]\nduration = 3\n", "x.toml");
  EXPECT_DOUBLE_EQ(s.run.duration, 3.0);  // an integer is fine for a float key
  EXPECT_FALSE(s.wind.enabled);
  EXPECT_DOUBLE_EQ(s.wind.relaxation, 1e-3);
  EXPECT_DOUBLE_EQ(s.fluid.density, 1.174);
}

TEST(Scene, PresenceOfWindAndRenderEnablesThem) {
  const Scene s = parse_scene("[wind]\n[render]\n", "x.toml");
  EXPECT_TRUE(s.wind.enabled);
  EXPECT_TRUE(s.render.enabled);
  const Scene off = parse_scene("[wind]\nenabled = false\n", "x.toml");
  EXPECT_FALSE(off.wind.enabled);
}

TEST(Scene, EveryShippedSceneParses) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kScenes)) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW({
      try {
        load_scene(entry.path().string());
      } catch (const SceneError& e) {
        ADD_FAILURE() << e.what();
      }
    });
    ++count;
  }
  EXPECT_GE(count, 2);
}

// A scene cut short fell back to defaults without a word. A cut at a line end cannot be told
// from a shorter scene (TOML has no end marker); every other cut of a shipped scene is refused
// (a header, string or array cut) or said (the last line has no newline: a value may be cut).
TEST(Scene, ACutShortSceneIsRefusedOrSaidUnlessCutAtALineEnd) {
  for (const char* name : {"onset.toml", "fig2a.toml", "test_small_bed.toml"}) {
    std::ifstream in(kScenes + "/" + name);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(text.empty());
    EXPECT_TRUE(parse_scene(text, name).warnings.empty()) << name << " is whole";
    int refused = 0, said = 0;
    for (std::size_t n = 1; n < text.size(); ++n) {
      if (text[n - 1] == '\n') continue;  // a line end: a valid shorter scene
      try {
        const Scene cut = parse_scene(text.substr(0, n), name);
        ASSERT_EQ(cut.warnings.size(), 1u) << name << " cut after " << n << " bytes";
        EXPECT_NE(cut.warnings[0].find("does not end with a newline"), std::string::npos);
        ++said;
      } catch (const SceneError&) {
        ++refused;
      }
    }
    EXPECT_GT(said, 0) << name;
    EXPECT_GT(refused, 0) << name;
  }
  // What the warning says: where, the line, and what to do.
  const Scene cut = parse_scene("[wind]\nshields = 0.0", "x.toml");
  ASSERT_EQ(cut.warnings.size(), 1u);
  EXPECT_EQ(cut.warnings[0],
            "x.toml:2: the last line ('shields = 0.0') does not end with a newline: if the file "
            "was cut short, its last value may be cut too and the tables after it lost; end the "
            "file with a newline when it is whole");
  EXPECT_NE(parse_scene("", "x.toml").warnings.at(0).find("x.toml is empty"), std::string::npos);
}

TEST(Scene, OnsetValues) {
  const Scene s = load_scene(kScenes + "/onset.toml");
  EXPECT_EQ(s.name, "onset");
  EXPECT_DOUBLE_EQ(s.run.duration, 6.0);
  EXPECT_DOUBLE_EQ(s.run.output_interval, 0.01);
  EXPECT_EQ(s.run.seed, 1u);
  EXPECT_DOUBLE_EQ(s.domain.width, 250);
  EXPECT_DOUBLE_EQ(s.domain.height, 75);
  EXPECT_EQ(s.grains.count, 500);
  EXPECT_DOUBLE_EQ(s.grains.d_mean, 200e-6);
  EXPECT_DOUBLE_EQ(s.grains.d_sigma, 0.15);
  EXPECT_EQ(s.grains.floor, Floor::kRough);
  EXPECT_EQ(s.trigger.count, 10);
  EXPECT_DOUBLE_EQ(s.contact.stiffness, 1e5);
  EXPECT_TRUE(s.wind.enabled);
  EXPECT_DOUBLE_EQ(s.wind.shields, 0.1);
  EXPECT_TRUE(s.wind.feedback);
  EXPECT_EQ(s.wind.drag, DragLaw::kCheng);
  EXPECT_DOUBLE_EQ(s.wind.lift, 0);
  EXPECT_DOUBLE_EQ(s.measure.start, 2.0);
  EXPECT_TRUE(s.render.enabled);
  EXPECT_DOUBLE_EQ(s.render.fps, 1000);  // sampled for 33x slow motion
  EXPECT_DOUBLE_EQ(s.render.playback_fps, 30);
  EXPECT_DOUBLE_EQ(s.render.t_end, 1.0);
  EXPECT_DOUBLE_EQ(s.render.trails, 0.01);
  EXPECT_EQ(s.render.width, 1920);
  EXPECT_EQ(s.render.height, 576);
  EXPECT_EQ(s.render.color_by, "speed");
  EXPECT_EQ(s.render.overlays, (std::vector<std::string>{"wind", "h0"}));
  EXPECT_EQ(s.render.movie, "onset.mp4");
}

TEST(Scene, Fig2aValues) {
  const Scene s = load_scene(kScenes + "/fig2a.toml");
  EXPECT_EQ(s.name, "fig2a");
  EXPECT_DOUBLE_EQ(s.run.duration, 14.0);
  EXPECT_DOUBLE_EQ(s.wind.shields, 0.006);  // below this code's onset
  // A captioned movie of the perturbations only, in 10x slow motion.
  EXPECT_TRUE(s.render.enabled);
  EXPECT_DOUBLE_EQ(s.render.fps / s.render.playback_fps, 10);
  EXPECT_DOUBLE_EQ(s.render.t_start, 8.8);
  EXPECT_DOUBLE_EQ(s.render.t_end, 12.2);
  // Three perturbations at 9, 10 and 11 s, each with a caption that names it.
  std::vector<Event> perturbs;
  for (const Event& e : s.events)
    if (e.kind == EventKind::kPerturb) perturbs.push_back(e);
  ASSERT_EQ(perturbs.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(perturbs[i].t, 9.0 + static_cast<double>(i));
    EXPECT_DOUBLE_EQ(perturbs[i].probability, 0.2);
  }
  EXPECT_EQ(s.events.size(), 8u);
  EXPECT_EQ(caption_at(s, 8.5), "");
  EXPECT_NE(caption_at(s, 8.9).find("below the onset"), std::string::npos);
  EXPECT_NE(caption_at(s, 9.5).find("t = 9 s: perturbation"), std::string::npos);
  EXPECT_EQ(caption_at(s, 11.0), "t = 11 s: third perturbation");
  EXPECT_NE(caption_at(s, 13.0), "");  // the last caption holds to the end
}

TEST(Scene, ExplicitGrainsAndEvents) {
  const Scene s = parse_scene(R"(
[[grain]]
x = 0.01
y = 0.002
vx = 1.5
fixed = true
[[grain]]
x = 0.02
y = 0.003
d = 3e-4
[[event]]
t = 1
shields = 0.2
t_end = 3
[[event]]
t = 4
perturb = true
)",
                              "x.toml");
  ASSERT_EQ(s.grains.explicit_grains.size(), 2u);
  // 500 generated, the second explicit grain (the first is fixed: floor) and 10 trigger grains.
  EXPECT_EQ(mobile_grain_count(s), 500 + 1 + 10);
  EXPECT_DOUBLE_EQ(s.grains.explicit_grains[0].vx, 1.5);
  EXPECT_TRUE(s.grains.explicit_grains[0].fixed);
  EXPECT_DOUBLE_EQ(s.grains.explicit_grains[0].d, 0);  // 0: grains.d_mean
  EXPECT_DOUBLE_EQ(s.grains.explicit_grains[1].d, 3e-4);
  ASSERT_EQ(s.events.size(), 2u);
  EXPECT_EQ(s.events[0].kind, EventKind::kShields);
  EXPECT_DOUBLE_EQ(s.events[0].shields, 0.2);
  EXPECT_DOUBLE_EQ(s.events[0].t_end, 3);
  EXPECT_EQ(s.events[1].kind, EventKind::kPerturb);
  EXPECT_LT(s.events[1].probability, 0);  // perturbation.probability applies
}

TEST(Scene, CaptionEvents) {
  const Scene s = parse_scene(R"([[event]]
t = 2.0
caption = "the wind rises"
t_end = 4
[[event]]
t = 1
shields = 0.2
[[event]]
t = 6
caption = ""
)",
                              "x.toml");
  ASSERT_EQ(s.events.size(), 3u);
  EXPECT_EQ(s.events[0].kind, EventKind::kCaption);
  EXPECT_DOUBLE_EQ(s.events[0].t, 2.0);
  EXPECT_DOUBLE_EQ(s.events[0].t_end, 4.0);
  EXPECT_EQ(s.events[0].caption, "the wind rises");
  EXPECT_EQ(s.events[1].kind, EventKind::kShields);
  EXPECT_TRUE(s.events[1].caption.empty());
  EXPECT_EQ(s.events[2].kind, EventKind::kCaption);  // empty text is allowed: it clears
  EXPECT_TRUE(s.events[2].caption.empty());
  EXPECT_LT(s.events[2].t_end, s.events[2].t);  // no t_end: until the next caption
  EXPECT_EQ(s.key_lines.at("event[0].caption"), 3);
}

TEST(Scene, CaptionAtFollowsTheTimeline) {
  // Out of file order on purpose; "b" has no t_end and lasts until "c" starts, "c" has a t_end,
  // "d" lasts to the end of the run; a perturb event in between is no caption.
  const Scene s = parse_scene(R"([[event]]
t = 5
caption = "c"
t_end = 6
[[event]]
t = 1
caption = "a"
t_end = 2
[[event]]
t = 3
caption = "b"
[[event]]
t = 4
perturb = true
[[event]]
t = 8
caption = "d"
)",
                              "x.toml");
  EXPECT_EQ(caption_at(s, 0.0), "");  // before the first caption
  EXPECT_EQ(caption_at(s, 0.999), "");
  EXPECT_EQ(caption_at(s, 1.0), "a");  // from its t on
  EXPECT_EQ(caption_at(s, 1.5), "a");
  EXPECT_EQ(caption_at(s, 2.0), "");  // gone at its t_end
  EXPECT_EQ(caption_at(s, 2.5), "");  // between captions
  EXPECT_EQ(caption_at(s, 3.0), "b");
  EXPECT_EQ(caption_at(s, 4.5), "b");  // the perturb event does not end it
  EXPECT_EQ(caption_at(s, 5.0), "c");  // the next caption replaces it
  EXPECT_EQ(caption_at(s, 6.0), "");   // after t_end, and "b" does not come back
  EXPECT_EQ(caption_at(s, 7.9), "");
  EXPECT_EQ(caption_at(s, 8.0), "d");
  EXPECT_EQ(caption_at(s, 1e6), "d");  // until the end of the run
  EXPECT_EQ(caption_at(parse_scene("", "x.toml"), 1.0), "");
}

TEST(Scene, CaptionAtOverlapsAndClears) {
  // A long caption interrupted by a short one comes back after it; an empty caption clears.
  const Scene s = parse_scene(R"([[event]]
t = 1
caption = "long"
t_end = 10
[[event]]
t = 2
caption = "short"
t_end = 3
[[event]]
t = 12
caption = "x"
[[event]]
t = 13
caption = ""
)",
                              "x.toml");
  EXPECT_EQ(caption_at(s, 1.5), "long");
  EXPECT_EQ(caption_at(s, 2.5), "short");  // the later start wins while both show
  EXPECT_EQ(caption_at(s, 3.5), "long");
  EXPECT_EQ(caption_at(s, 10.0), "");
  EXPECT_EQ(caption_at(s, 12.5), "x");
  EXPECT_EQ(caption_at(s, 13.0), "");
  EXPECT_EQ(caption_at(s, 100.0), "");
}

TEST(Scene, NameFromTableAndOptionalValues) {
  const Scene s = parse_scene(
      "[scene]\nname = \"mine\"\n[grains]\nbed_seed = 42\n[contact]\nrestitution = 0.65\n",
      "x.toml");
  EXPECT_EQ(s.name, "mine");
  EXPECT_EQ(s.grains.bed_seed, std::optional<std::uint64_t>(42));
  EXPECT_EQ(s.contact.restitution, std::optional<double>(0.65));
}

// ---- Overrides ---------------------------------------------------------------------------------

TEST(Scene, OverridesOfEveryKind) {
  const Scene s = parse_scene(
      "[wind]\nshields = 0.1\n", "x.toml",
      {"wind.shields=0.05", "run.seed=7", "wind.feedback=false", "grains.floor=flat",
       "contact.damping=\"full\"", "render.overlays=[\"wind\",\"h0\"]", " run.duration = 2 "});
  EXPECT_DOUBLE_EQ(s.wind.shields, 0.05);
  EXPECT_EQ(s.run.seed, 7u);
  EXPECT_FALSE(s.wind.feedback);
  EXPECT_EQ(s.grains.floor, Floor::kFlat);
  EXPECT_EQ(s.contact.damping, Damping::kFull);
  EXPECT_EQ(s.render.overlays, (std::vector<std::string>{"wind", "h0"}));
  EXPECT_TRUE(s.render.enabled);  // any --set render.* enables rendering
  EXPECT_DOUBLE_EQ(s.run.duration, 2.0);
}

TEST(Scene, SetWindEnablesWind) {
  EXPECT_TRUE(parse_scene("", "x.toml", {"wind.shields=0.2"}).wind.enabled);
  EXPECT_FALSE(parse_scene("[wind]\n", "x.toml", {"wind.enabled=false"}).wind.enabled);
  EXPECT_FALSE(parse_scene("", "x.toml", {"run.seed=3"}).wind.enabled);
}

TEST(Scene, OverridesApplyAfterTheFile) {
  const Scene s = parse_scene("[grains]\nd_mean = 1e-4\n", "x.toml", {"grains.d_mean=3e-4"});
  EXPECT_DOUBLE_EQ(s.grains.d_mean, 3e-4);
}

// ---- key_lines and where() ---------------------------------------------------------------------

TEST(Scene, KeyLinesAndWhere) {
  const Scene s = parse_scene(
      "# comment\n[run]\nseed = 3\n\n[wind]\nshields = 0.2\n[[event]]\nt = 1\nperturb = true\n",
      "dir/x.toml", {"wind.shields=0.3"});
  EXPECT_EQ(s.key_lines.at("run.seed"), 3);
  EXPECT_EQ(s.key_lines.at("event[0].t"), 8);
  EXPECT_EQ(s.where("run.seed"), "dir/x.toml:3: run.seed");
  EXPECT_EQ(s.where("event[0].perturb"), "dir/x.toml:9: event[0].perturb");
  EXPECT_EQ(s.where("run.dt"), "dir/x.toml: run.dt");
  EXPECT_EQ(s.where("wind.shields"), "--set wind.shields");  // the value in force came from --set
}

// ---- Errors ------------------------------------------------------------------------------------

TEST(SceneError, UnknownKeySuggestsTheClosest) {
  EXPECT_EQ(error_of("[run]\nseed = 1\n\n\n\n[wind]\nshelds = 0.1\n"),
            "x.toml:7: wind.shelds: unknown key (did you mean wind.shields?)");
  EXPECT_EQ(error_of("[wind]\nbanana = 1\n")
                .rfind("x.toml:2: wind.banana: unknown key ([wind] keys: ", 0),
            0u);
  EXPECT_EQ(error_of("[run]\nshields = 1\n"),
            "x.toml:2: run.shields: unknown key (did you mean wind.shields?)");
}

TEST(SceneError, UnknownTableAndTopLevelKey) {
  EXPECT_EQ(error_of("\n[wnd]\nshields = 0.1\n"),
            "x.toml:2: wnd: unknown table (did you mean wind?)");
  EXPECT_NE(error_of("[zzzzzz]\n").find("tables: [scene], [run]"), std::string::npos);
  EXPECT_EQ(error_of("seed = 2\n"),
            "x.toml:1: seed: unknown key (keys go in a table: did you mean run.seed?)");
}

TEST(SceneError, WrongType) {
  EXPECT_EQ(error_of("[run]\n\n\n\nseed = \"one\"\n"),
            "x.toml:5: run.seed: expected an integer (got string)");
  EXPECT_EQ(error_of("[grains]\ncount = 3.0\n"),
            "x.toml:2: grains.count: expected an integer (got float)");
  EXPECT_EQ(error_of("[wind]\nfeedback = \"true\"\n"),
            "x.toml:2: wind.feedback: expected true or false (got string)");
  EXPECT_EQ(error_of("[run]\nduration = \"long\"\n"),
            "x.toml:2: run.duration: expected a number (got string)");
  EXPECT_EQ(error_of("run = 3\n"), "x.toml:1: run: expected a table [run] (got integer)");
  EXPECT_EQ(error_of("[[grains]]\n"), "x.toml:1: grains: expected a table [grains] (got array)");
  EXPECT_EQ(error_of("[grain]\nx = 1\n"), "x.toml:1: grain: expected [[grain]] tables (got table)");
  EXPECT_EQ(error_of("[wind]\nexposure = 1\n"),
            "x.toml:2: wind.exposure: expected true or false (got integer)");
  EXPECT_EQ(error_of("", {"wind.exposure=yes"}),
            "--set wind.exposure: expected true or false (got string)");
}

TEST(SceneError, ExposureNeedsTheWindAndADragLaw) {
  EXPECT_TRUE(parse_scene("[wind]\nexposure = true\n", "x.toml").wind.exposure);
  EXPECT_TRUE(parse_scene("", "x.toml", {"wind.exposure=true"}).wind.enabled);  // as any wind key
  EXPECT_EQ(error_of("[wind]\ndrag = \"none\"\nexposure = true\n"),
            "x.toml:3: wind.exposure: the force on an exposed cap is the drag law's and needs one "
            "(wind.drag = cheng or durst)");
  EXPECT_EQ(error_of("[wind]\nenabled = false\nexposure = true\n"),
            "x.toml:3: wind.exposure: needs the wind (a [wind] table; wind.enabled = false here)");
  EXPECT_EQ(error_of("[wind]\ndrag = \"none\"\nexposure = false\n"), "");  // off needs nothing
}

TEST(SceneError, OutOfRange) {
  EXPECT_EQ(error_of("[grains]\n\nd_mean = -0.0002\n"),
            "x.toml:3: grains.d_mean: must be > 0 m (got -0.0002)");
  EXPECT_EQ(error_of("[run]\ndt_fraction = 0.7\n"),
            "x.toml:2: run.dt_fraction: must be <= 0.5 (got 0.7)");
  EXPECT_EQ(error_of("[run]\nseed = -1\n"), "x.toml:2: run.seed: must be >= 0 (got -1)");
  EXPECT_EQ(error_of("[render]\nwidth = 1921\n"),
            "x.toml:2: render.width: must be even (got 1921)");
  EXPECT_EQ(error_of("[contact]\nrestitution = 0\n"),
            "x.toml:2: contact.restitution: must be > 0 (got 0)");
  EXPECT_EQ(error_of("[domain]\nwidth = 2\n"),
            "x.toml:2: domain.width: must be >= 4 D_mean (got 2)");
  EXPECT_EQ(error_of("[run]\nduration = inf\n"),
            "x.toml:2: run.duration: must be a finite number (got inf)");
  EXPECT_EQ(error_of("[trigger]\nheight_min = 40\n"),
            "x.toml:2: trigger.height_min: must be <= trigger.height_max = 30 D_mean (got 40)");
}

// wind.shields = 1e308 ran into a numerical failure (exit 3) that did not name the key. The scene,
// its events and --set keep to the model's bound (kMaxShields).
TEST(SceneError, ShieldsNumbersPastTheModelsBoundAreRefused) {
  EXPECT_EQ(error_of("", {"wind.shields=1e308"}), "--set wind.shields: must be <= 10 (got 1e+308)");
  EXPECT_EQ(error_of("[wind]\nshields = 10.5\n"),
            "x.toml:2: wind.shields: must be <= 10 (got 10.5)");
  EXPECT_EQ(error_of("[[event]]\nt = 1\nshields = 1e308\n"),
            "x.toml:3: event[0].shields: must be <= 10 (got 1e+308)");
  EXPECT_EQ(error_of("[wind]\nshields = 10\n[[event]]\nt = 1\nshields = 10\n"), "");
}

TEST(SceneError, BadEnum) {
  EXPECT_EQ(error_of("[wind]\n\n\n\n\n\n\n\ndrag = \"stokes\"\n"),
            "x.toml:9: wind.drag: must be one of cheng, durst, none (got \"stokes\")");
  EXPECT_EQ(error_of("[render]\noverlays = [\"wind\", \"fog\"]\n"),
            "x.toml:2: render.overlays[1]: must be one of wind, concentration, momentum, h0 (got "
            "\"fog\")");
}

TEST(SceneError, BadGrain) {
  const std::string grain = "[[grain]]\nx = 0.01\ny = 0.001\n";
  EXPECT_EQ(error_of(grain + grain + grain + grain + "d = -1e-4\n"),
            "x.toml:13: grain[3].d: must be >= 0 m (got -0.0001)");
  EXPECT_EQ(error_of("[[grain]]\nx = 0.06\ny = 0.001\n"),
            "x.toml:2: grain[0].x: must be < domain.width * grains.d_mean = 0.05 m (got 0.06)");
  EXPECT_EQ(error_of("[[grain]]\nx = 0.01\n"),
            "x.toml:1: grain[0]: needs x and y (m, the centre of the grain)");
  EXPECT_EQ(error_of("[[grain]]\nx = 0.01\ny = 0.001\nvz = 1\n"),
            "x.toml:4: grain[0].vz: unknown key (did you mean grain[0].vx?)");
  // The domain check uses the resolved d_mean, --set included.
  EXPECT_EQ(error_of("[[grain]]\nx = 0.04\ny = 0.001\n", {"grains.d_mean=1e-4"}),
            "x.toml:2: grain[0].x: must be < domain.width * grains.d_mean = 0.025 m (got 0.04)");
}

TEST(SceneError, BadEvent) {
  EXPECT_EQ(error_of("[[event]]\nt = 1\n"),
            "x.toml:1: event[0]: give exactly one of perturb = true, shields = X or caption = "
            "\"...\"");
  EXPECT_EQ(error_of("[[event]]\nperturb = true\n"), "x.toml:1: event[0]: needs a time t (s)");
  EXPECT_EQ(error_of("[[event]]\nt = 1\nperturb = true\nshields = 0.1\n"),
            "x.toml:1: event[0]: give exactly one of perturb = true, shields = X or caption = "
            "\"...\"");
  EXPECT_EQ(error_of("[[event]]\nt = 2\nshields = 0.1\nt_end = 1\n"),
            "x.toml:4: event[0].t_end: must be > event[0].t = 2 s (got 1)");
  EXPECT_EQ(error_of("[[event]]\nt = -1\nperturb = true\n"),
            "x.toml:2: event[0].t: must be >= 0 s (got -1)");
  EXPECT_EQ(error_of("[[event]]\nt = 1\nshields = 0.1\nprobability = 0.5\n"),
            "x.toml:4: event[0].probability: only applies to a perturb event");
  EXPECT_EQ(error_of("[[event]]\nt = 1\nperturb = false\n"),
            "x.toml:3: event[0].perturb: must be true (leave it out for a shields or caption "
            "event)");
}

TEST(SceneError, BadCaptionEvent) {
  const std::string one_of = "give exactly one of perturb = true, shields = X or caption = \"...\"";
  EXPECT_EQ(error_of("[[event]]\nt = 1\ncaption = \"a\"\nshields = 0.1\n"),
            "x.toml:1: event[0]: " + one_of);
  EXPECT_EQ(error_of("[[event]]\nt = 1\ncaption = \"a\"\nperturb = true\n"),
            "x.toml:1: event[0]: " + one_of);
  EXPECT_EQ(error_of("[[event]]\nt = 1\nperturb = true\n[[event]]\nt = 2\ncaption = 3\n"),
            "x.toml:6: event[1].caption: expected a string (got integer)");
  EXPECT_EQ(error_of("[[event]]\ncaption = \"a\"\n"), "x.toml:1: event[0]: needs a time t (s)");
  EXPECT_EQ(error_of("[[event]]\nt = 2\ncaption = \"a\"\nt_end = 2\n"),
            "x.toml:4: event[0].t_end: must be > event[0].t = 2 s (got 2)");
  EXPECT_EQ(error_of("[[event]]\nt = 1\ncaption = \"a\"\nprobability = 0.5\n"),
            "x.toml:4: event[0].probability: only applies to a perturb event");
  EXPECT_EQ(error_of("[[event]]\nt = 1\nperturb = true\nt_end = 2\n"),
            "x.toml:4: event[0].t_end: only applies to a shields event (the end of a ramp) or a "
            "caption event (when it goes)");
  EXPECT_EQ(error_of("[[event]]\nt = 1\ncaptoin = \"a\"\n"),
            "x.toml:3: event[0].captoin: unknown key (did you mean event[0].caption?)");
}

TEST(SceneError, BadOverride) {
  EXPECT_EQ(error_of("", {"wind.shields=-1"}), "--set wind.shields: must be >= 0 (got -1)");
  EXPECT_EQ(error_of("", {"wind.shields"}),
            "--set wind.shields: expected KEY=VALUE (e.g. wind.shields=0.05)");
  EXPECT_EQ(error_of("", {"wind.shields="}),
            "--set wind.shields: missing value (expected KEY=VALUE)");
  EXPECT_EQ(error_of("", {"wind.shelds=0.1"}),
            "--set wind.shelds: unknown key (did you mean wind.shields?)");
  EXPECT_EQ(error_of("", {"seed=3"}),
            "--set seed: unknown key (keys go in a table: did you mean run.seed?)");
  EXPECT_EQ(
      error_of("", {"grain.x=1"}),
      "--set grain.x: [[grain]] entries cannot be set with --set (write them in the scene file)");
  EXPECT_EQ(error_of("", {"event[0].t=1"}).rfind("--set event[0].t: [[event]] entries cannot", 0),
            0u);
  EXPECT_EQ(error_of("", {"run.seed=7x"}), "--set run.seed: expected an integer (got string)");
  EXPECT_EQ(error_of("", {"grains.count=3.0"}),
            "--set grains.count: expected an integer (got float)");
  EXPECT_EQ(
      error_of("", {"render.overlays=[\"wind\""}).rfind("--set render.overlays: invalid value", 0),
      0u);
  EXPECT_EQ(error_of("", {"grains.floor=stone"}),
            "--set grains.floor: must be one of rough, flat (got \"stone\")");
}

TEST(SceneError, MissingFile) {
  try {
    load_scene("no/such/scene.toml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_STREQ(e.what(), "no/such/scene.toml: no such scene file");
  }
}

TEST(SceneError, InvalidToml) {
  const std::string message = error_of("[run]\nduration = = 3\n");
  EXPECT_EQ(message.rfind("x.toml:2:", 0), 0u) << message;
  EXPECT_NE(message.find("invalid TOML"), std::string::npos) << message;
}

TEST(SceneError, InvalidTomlFileNamesTheFile) {
  const auto path = std::filesystem::temp_directory_path() / "saltation_test_scene_bad.toml";
  std::ofstream(path) << "[wind\nshields = 1\n";
  try {
    load_scene(path.string());
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ":1:", 0), 0u) << e.what();
  }
  std::filesystem::remove(path);
}

// ---- Numerical presets (docs/accuracy.md) -------------------------------------------------------

TEST(ScenePreset, StandardIsTheDefaults) {
  const Scene none = parse_scene("", "x.toml");
  const Scene standard = parse_scene("[run]\npreset = \"standard\"\n", "x.toml");
  EXPECT_TRUE(none.run.preset.empty());
  EXPECT_EQ(standard.run.preset, "standard");
  EXPECT_EQ(standard.run.dt_fraction, none.run.dt_fraction);
  EXPECT_EQ(standard.wind.update_interval, none.wind.update_interval);
  EXPECT_EQ(standard.wind.grid, none.wind.grid);
  EXPECT_EQ(standard.run.skin, none.run.skin);
  EXPECT_EQ(standard.wind.relaxation, none.wind.relaxation);
  EXPECT_EQ(standard.contact.stiffness, none.contact.stiffness);  // physics: no preset touches it
}

TEST(ScenePreset, ReferenceAndDraftSetTheNumericalKnobs) {
  const Scene ref = parse_scene("", "x.toml", {"run.preset=reference"});
  EXPECT_DOUBLE_EQ(ref.run.dt_fraction, 1.0 / 50);
  EXPECT_EQ(ref.wind.update_interval, 1);
  EXPECT_DOUBLE_EQ(ref.wind.grid, 0.125);
  EXPECT_FALSE(ref.wind.enabled) << "a preset must not switch the wind on";
  const Scene draft = parse_scene("", "x.toml", {"run.preset=draft"});
  const Scene none = parse_scene("", "x.toml");
  EXPECT_GT(draft.run.dt_fraction, none.run.dt_fraction);  // cheaper: a longer step
  EXPECT_DOUBLE_EQ(draft.contact.stiffness, none.contact.stiffness);
  // The draft's coarse step keeps the model's mean restitution; the others need no calibration.
  EXPECT_TRUE(draft.run.calibrate_damping);
  EXPECT_FALSE(ref.run.calibrate_damping);
  EXPECT_FALSE(none.run.calibrate_damping);
  EXPECT_FALSE(parse_scene("", "x.toml", {"run.preset=draft", "run.calibrate_damping=false"})
                   .run.calibrate_damping);
}

TEST(ScenePreset, ExplicitKeysInTheFileOrSetWinOverThePreset) {
  // A key in the file wins over a preset from --set, and a --set over a preset in the file.
  const Scene a = parse_scene("[run]\ndt_fraction = 0.04\n[wind]\ngrid = 0.5\n", "x.toml",
                              {"run.preset=reference"});
  EXPECT_DOUBLE_EQ(a.run.dt_fraction, 0.04);
  EXPECT_DOUBLE_EQ(a.wind.grid, 0.5);
  EXPECT_EQ(a.wind.update_interval, 1);  // not given: the preset's
  const Scene b =
      parse_scene("[run]\npreset = \"reference\"\n", "x.toml", {"wind.update_interval=7"});
  EXPECT_DOUBLE_EQ(b.run.dt_fraction, 1.0 / 50);
  EXPECT_EQ(b.wind.update_interval, 7);
  // The order of --set does not matter.
  const Scene c = parse_scene("", "x.toml", {"run.dt_fraction=0.03", "run.preset=reference"});
  EXPECT_DOUBLE_EQ(c.run.dt_fraction, 0.03);
}

TEST(ScenePreset, UnknownPresetIsRefusedWithTheChoices) {
  const std::string message = error_of("[run]\npreset = \"fast\"\n");
  EXPECT_EQ(message.rfind("x.toml:2: run.preset", 0), 0u) << message;
  EXPECT_NE(message.find("must be one of draft, standard, reference"), std::string::npos)
      << message;
}

}  // namespace
}  // namespace saltation
