// Signal CSV files: header of names, optional t column, and each malformed input named by line.
#include <gtest/gtest.h>

#include <string>

#include "nadir/stl/error.hpp"
#include "nadir/stl/signal_csv.hpp"

namespace nadir::stl {
namespace {

std::string error_of(std::string_view text) {
  try {
    parse_signal_csv(text, "s.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return "";
}

TEST(SignalCsv, ReadsNamesValuesAndTheTimeColumn) {
  const SignalTable t = parse_signal_csv("t, f ,zmax\r\n0,50,0.1\n0.5, 49.5 ,inf\n\n1.0,-inf,+2\n", "s.csv");
  EXPECT_EQ(t.names, (std::vector<std::string>{"f", "zmax"}));
  EXPECT_EQ(t.num_samples, 3);
  EXPECT_EQ(t.values, (std::vector<double>{50, 0.1, 49.5, std::numeric_limits<double>::infinity(),
                                           -std::numeric_limits<double>::infinity(), 2}));
  EXPECT_EQ(t.t, (std::vector<double>{0, 0.5, 1.0}));
  EXPECT_EQ(dt_from_time_column(t), 0.5);
}

TEST(SignalCsv, WithoutTimeColumnEverySignalIsKept) {
  const SignalTable t = parse_signal_csv("\"y\",x\n1,2\n", "s.csv");
  EXPECT_EQ(t.names, (std::vector<std::string>{"y", "x"}));
  EXPECT_TRUE(t.t.empty());
  EXPECT_THROW(dt_from_time_column(t), InputError);
}

TEST(SignalCsv, MalformedInputNamesTheLineAndColumn) {
  EXPECT_NE(error_of("y,z\n1,2\n3\n").find("s.csv:3: ragged row: 1 cells, the header has 2"), std::string::npos);
  EXPECT_NE(error_of("y,z\n1,2,3\n").find("s.csv:2: ragged row"), std::string::npos);
  EXPECT_NE(error_of("t,y\n0,1\n1,abc\n").find("s.csv:3: column 'y': 'abc' is not a number"), std::string::npos);
  EXPECT_NE(error_of("y\n1\n\n\nnan\n").find("s.csv:5: column 'y' is NaN"), std::string::npos);
  EXPECT_NE(error_of("y\n1e999\n").find("is not a number"), std::string::npos);
  EXPECT_NE(error_of("y\n\n").find("no data rows"), std::string::npos);
  EXPECT_NE(error_of("").find("empty signal file"), std::string::npos);
  EXPECT_NE(error_of("y,y\n1,2\n").find("'y' appears twice"), std::string::npos);
  EXPECT_NE(error_of("y,,z\n1,2,3\n").find("column 2 of the header has no name"), std::string::npos);
  EXPECT_NE(error_of("t\n0\n").find("names no signal column"), std::string::npos);
  EXPECT_THROW(read_signal_csv("/nonexistent/nadir/signal.csv"), InputError);
}

TEST(SignalCsv, NonUniformTimeColumnIsRefused) {
  const SignalTable t = parse_signal_csv("t,y\n0,1\n0.1,1\n0.3,1\n", "s.csv");
  try {
    dt_from_time_column(t, "s.csv");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not uniformly spaced"), std::string::npos) << e.what();
  }
  EXPECT_THROW(dt_from_time_column(parse_signal_csv("t,y\n1,1\n0,1\n", "s.csv")), InputError);
}

}  // namespace
}  // namespace nadir::stl
