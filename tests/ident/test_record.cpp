// Record CSV format: parsing, exact round trip, and every kind of bad record.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/units.hpp"
#include "common/input_error.hpp"
#include "ident/identify.hpp"
#include "ident/record.hpp"
#include "synthetic_drop.hpp"

using namespace pfw;
using namespace pfw::ident;

TEST(Record, ParsesMetadataAndColumns) {
  const std::string text =
      "# rpm = 131\n# mass_kg = 34.55\n# fill_pct = 90\n# gravity_mps2 = 9.81\n# operator = J. Doe, run 7\n"
      "# a plain comment\n"
      "time_s, accel_mps2 ,wheel_angle_rad\n0,0,0.5\n0.002,-9.81,1.0\n\n0.004,+1e-3,6.28\n";
  const auto r = parse_record_csv(text, "t.csv");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.metadata.at("rpm"), "131");
  EXPECT_EQ(r.metadata.at("operator"), "J. Doe, run 7");  // unknown keys pass through
  EXPECT_DOUBLE_EQ(*r.meta_number("mass_kg"), 34.55);
  EXPECT_DOUBLE_EQ(r.accel_mps2[2], 1e-3);
  ASSERT_TRUE(r.wheel_angle_rad);
  EXPECT_DOUBLE_EQ((*r.wheel_angle_rad)[1], 1.0);
  EXPECT_EQ(r.source_line[2], 11u);  // blank line skipped, numbering kept
  EXPECT_EQ(r.where(2), "line 11");
}

TEST(Record, RoundTripIsExact) {
  test::DropSpec s;
  s.fn_hz = 4.2;
  s.zeta = 0.15;
  auto rec = test::make_drop(s);
  std::vector<double> ang;
  for (std::size_t i = 0; i < rec.size(); ++i) ang.push_back(std::fmod(0.1 * double(i) + 1.0 / 3.0, units::kTwoPi));
  rec.wheel_angle_rad = ang;
  rec.metadata["note"] = "keeps = signs";
  const auto path = (std::filesystem::temp_directory_path() / "pfw_roundtrip.csv").string();
  write_record_csv(path, rec);
  const auto back = read_record_csv(path);
  EXPECT_EQ(back.time_s, rec.time_s);  // bit for bit
  EXPECT_EQ(back.accel_mps2, rec.accel_mps2);
  EXPECT_EQ(*back.wheel_angle_rad, *rec.wheel_angle_rad);
  EXPECT_EQ(back.metadata, rec.metadata);
  std::filesystem::remove(path);
}

namespace {
// Parses text and returns the InputError it must raise.
InputError refusal(const std::string& text) {
  try {
    parse_record_csv(text, "bad.csv");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "record accepted:\n" << text;
  return InputError("", "", "", "");
}
}  // namespace

TEST(Record, BadRecordsNameLineAndRule) {
  struct Case {
    std::string text, where, rule_part;
  };
  const Case cases[] = {
      {"time_s,accel_mps2\n0,0\n0.002,abc\n", "line 3", "not a number"},
      {"time_s,accel_mps2\n0,0\n0.002,1.5x\n", "line 3", "not a number"},
      {"time_s,accel_mps2\n0,0\n0.002,\n", "line 3", "not a number"},
      {"time_s,accel_mps2\n0,0\n0.002,0\n0.002,0\n", "line 4", "time_s must increase"},
      {"time_s,accel_mps2\n0,0\n0.002,0\n0.001,0\n", "line 4", "time_s must increase"},
      {"time_s,accel_mps2\n0,0\n0.002,0\n0.004,0\n0.007,0\n0.009,0\n", "line 5", "not evenly sampled"},
      {"time_s,accel_mps2\n0,0\n0.002,nan\n", "line 3", "NaN or infinite"},
      {"time_s,accel_mps2\n0,inf\n0.002,0\n", "line 2", "NaN or infinite"},
      {"time_s,accel_mps2\n0,0\n0.002,-Infinity\n", "line 3", "NaN or infinite"},
      {"# mass_kg = 3\ntime_s,wheel_angle_rad\n0,0\n", "line 2", "missing column 'accel_mps2'"},
      {"accel_mps2\n0\n", "line 1", "missing column 'time_s'"},
      {"time_s,accel_mps2\n0,0\n0.002,0,1\n", "line 3", "expected 2 cells"},
      {"# mass_kg = heavy\ntime_s,accel_mps2\n0,0\n0.002,0\n", "line 1", "must be a finite number"},
      {"time_s,accel_mps2,wheel_angle_rad\n0,0,0\n0.002,0,6.2832\n", "line 3", "[0, 2 pi)"},
      {"time_s,accel_mps2\n0,0\n", "line 1", "too few samples"},
      {"# only = metadata\n", "line 1", "no header"},
      // Found by fuzzing (tests/fuzz/findings/fuzz_record_csv): steps with no finite rate.
      {"time_s,accel_mps2\n-1e308,0\n1e308,0\n", "line 3", "no finite sampling rate"},
      {"time_s,accel_mps2\n0,0\n1e-320,0\n", "line 3", "no finite sampling rate"},
  };
  for (const auto& c : cases) {
    const auto e = refusal(c.text);
    EXPECT_EQ(e.file(), "bad.csv");
    EXPECT_EQ(e.where(), c.where) << c.text;
    EXPECT_NE(e.rule().find(c.rule_part), std::string::npos) << e.what();
  }
}

TEST(Record, TooShortForWindowAndNoImpact) {
  test::DropSpec s;
  s.after_s = 1.0;  // the default window is 2 s
  auto rec = parse_record_csv(format_record_csv(test::make_drop(s)), "short.csv");
  try {
    identify(rec, IdentOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.rule().find("too few samples for the window"), std::string::npos) << e.what();
    EXPECT_EQ(e.where(), "line " + std::to_string(rec.source_line.back()));
  }
  IdentOptions shorter;
  shorter.window_s = 0.8;
  EXPECT_NO_THROW(identify(rec, shorter));
  for (double& a : rec.accel_mps2) a *= 0.01;  // no free fall
  EXPECT_THROW(identify(rec, shorter), InputError);
}

TEST(Record, MassFromMetadataOrOverride) {
  test::DropSpec s;
  auto rec = test::make_drop(s);
  const auto a = identify(rec, IdentOptions{});
  EXPECT_DOUBLE_EQ(a.mass_kg, 34.55);
  IdentOptions o;
  o.mass_kg = 10.0;
  const auto b = identify(rec, o);
  EXPECT_DOUBLE_EQ(b.mass_kg, 10.0);
  // k = m wn^2 scales with the mass at the same frequencies.
  EXPECT_NEAR(b.pia.params.k_N_per_m / a.pia.params.k_N_per_m, 10.0 / 34.55, 1e-12);
  rec.metadata.erase("mass_kg");
  EXPECT_THROW(identify(rec, IdentOptions{}), InputError);
  EXPECT_NO_THROW(identify(rec, o));
}

TEST(Record, VirtualRecordGoesThroughTheSamePath) {
  // What a simulation does with its virtual accelerometer.
  test::DropSpec s;
  const auto file_like = test::make_drop(s);
  auto v = virtual_record(file_like.accel_mps2, 500.0, file_like.metadata, "run_001/accel");
  EXPECT_EQ(v.source_file, "run_001/accel");
  EXPECT_TRUE(v.source_line.empty());
  const auto a = identify(v, IdentOptions{});
  const auto b = identify(file_like, IdentOptions{});
  EXPECT_EQ(a.pia.params.zeta, b.pia.params.zeta);
  EXPECT_EQ(a.timefit.params.fn_hz, b.timefit.params.fn_hz);
  std::vector<double> bad(100, 0.0);
  bad[40] = std::nan("");
  try {
    virtual_record(bad, 500.0, {}, "run_002/accel");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "sample 40");
  }
}
