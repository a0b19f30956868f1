// Records in an HDF5 group: exact round trip, and refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/input_error.hpp"
#include "io/record_h5.hpp"
#include "synthetic_drop.hpp"

using namespace pfw;

TEST(RecordH5, RoundTripIsExact) {
  test::DropSpec s;
  auto rec = test::make_drop(s);
  std::vector<double> ang(rec.size());
  for (std::size_t i = 0; i < ang.size(); ++i) ang[i] = std::fmod(0.01 * double(i), 6.28);
  rec.wheel_angle_rad = ang;
  rec.metadata["note"] = "virtual accelerometer";
  const auto path = (std::filesystem::temp_directory_path() / "pfw_rec.h5").string();
  std::filesystem::remove(path);
  io::write_record_h5(path, "/drops/run_001", rec);
  io::write_record_h5(path, "/drops/run_001", rec);  // replaces the group
  const auto back = io::read_record_h5(path, "/drops/run_001");
  EXPECT_EQ(back.time_s, rec.time_s);
  EXPECT_EQ(back.accel_mps2, rec.accel_mps2);
  EXPECT_EQ(*back.wheel_angle_rad, ang);
  EXPECT_EQ(back.metadata, rec.metadata);
  EXPECT_THROW(io::read_record_h5(path, "/drops/none"), InputError);
  std::filesystem::remove(path);
  EXPECT_THROW(io::read_record_h5(path, "/drops/run_001"), InputError);
}
