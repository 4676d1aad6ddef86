#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

std::vector<std::string> split(const std::string& line, char by) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(line);
  while (std::getline(in, part, by))
    parts.push_back(part);
  if (!line.empty() && line.back() == by) parts.emplace_back();
  return parts;
}

std::vector<std::string> lines_of(const std::string& text) {
  EXPECT_EQ(text.back(), '\n');
  return split(text.substr(0, text.size() - 1), '\n');
}

class CsvExportTest : public ::testing::Test {
 protected:
  CsvExportTest() : store_(folder_.file("csv.db")) { id_ = store_.begin_session("v", "{}", 1000); }
  std::string export_text(double from_t, double to_t, std::vector<std::string> fields) {
    std::ostringstream out;
    store_.export_csv(id_, from_t, to_t, fields, out);
    return out.str();
  }
  test::TempFolder folder_;
  SessionStore store_;
  std::int64_t id_ = 0;
};

TEST_F(CsvExportTest, TheHeaderNamesEveryColumnWithItsUnit) {
  test::write_session_data(store_.path(), id_, test::synthetic_samples(3, 1000));
  const auto lines = lines_of(export_text(0, 1, {"p", "theta", "torque", "mode"}));
  const auto header = split(lines.at(0), ',');
  ASSERT_EQ(header.size(), 1u + 3 + 9 + 9 + 1);
  EXPECT_EQ(header[0], "t [s]");
  EXPECT_EQ(header[1], "p_x [m]");
  EXPECT_EQ(header[4], "theta_1 [rad]");
  EXPECT_EQ(header[13], "torque_1 [N m]");
  EXPECT_EQ(header[22], "mode");
  EXPECT_EQ(lines.size(), 4u);
}

TEST_F(CsvExportTest, NumbersRoundTripToFullPrecision) {
  const auto samples = test::synthetic_samples(500, 1000);
  test::write_session_data(store_.path(), id_, samples);
  const auto lines = lines_of(export_text(-std::numeric_limits<double>::infinity(),
                                          std::numeric_limits<double>::infinity(), {}));
  ASSERT_EQ(lines.size(), samples.size() + 1);
  const auto header = split(lines[0], ',');
  // Header column -> index in kValueColumns.
  std::vector<int> value_index(header.size(), -1);
  for (std::size_t h = 1; h < header.size(); ++h) {
    for (std::size_t c = 0; c < kValueColumns.size(); ++c) {
      if (header[h].rfind(std::string(kValueColumns[c]) + " [", 0) == 0) {
        value_index[h] = static_cast<int>(c);
      }
    }
  }
  for (std::size_t row = 0; row < samples.size(); ++row) {
    const auto cells = split(lines[row + 1], ',');
    ASSERT_EQ(cells.size(), header.size());
    const SampleValues want = sample_values(samples[row]);
    EXPECT_EQ(std::strtod(cells[0].c_str(), nullptr), samples[row].t_s);
    std::size_t compared = 0;
    for (std::size_t h = 1; h < cells.size(); ++h) {
      if (header[h] == "mode") {
        EXPECT_EQ(cells[h], controller::to_string(samples[row].mode));
      } else {
        ASSERT_GE(value_index[h], 0) << header[h];
        EXPECT_EQ(std::strtod(cells[h].c_str(), nullptr),
                  want[static_cast<std::size_t>(value_index[h])])
            << header[h] << " row " << row;
        ++compared;
      }
    }
    EXPECT_EQ(compared, kValueColumns.size());
  }
}

TEST_F(CsvExportTest, ATimeRangeAndFieldsSelectRowsAndColumns) {
  test::write_session_data(store_.path(), id_, test::synthetic_samples(1000, 1000));
  const auto lines = lines_of(export_text(0.25, 0.5, {"timing"}));
  ASSERT_EQ(lines.size(), 1u + 251);
  EXPECT_EQ(lines[0], "t [s],latency_us [us],compute_us [us]");
  EXPECT_EQ(lines[1].substr(0, 5), "0.25,");
}

TEST_F(CsvExportTest, ANaNIsAnEmptyCell) {
  auto samples = test::synthetic_samples(1, 1000);
  samples[0].latency_us = std::numeric_limits<double>::quiet_NaN();
  test::write_session_data(store_.path(), id_, samples);
  const auto lines = lines_of(export_text(0, 1, {"timing"}));
  const auto cells = split(lines.at(1), ',');
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(cells[1], "");
  EXPECT_FALSE(cells[2].empty());
}

TEST_F(CsvExportTest, LinesAreStreamedOneByOne) {
  test::write_session_data(store_.path(), id_, test::synthetic_samples(20, 1000));
  int calls = 0;
  store_.export_csv(id_, 0, 1, std::vector<std::string>{"p"}, [&](std::string_view line) {
    EXPECT_EQ(line.back(), '\n');
    EXPECT_EQ(line.find('\n'), line.size() - 1);
    ++calls;
  });
  EXPECT_EQ(calls, 21);
}

TEST_F(CsvExportTest, BadRequestsAreRefusedBeforeAnythingIsWritten) {
  std::ostringstream out;
  EXPECT_THROW(store_.export_csv(id_ + 1, 0, 1, {}, out), NotFoundError);
  EXPECT_THROW(store_.export_csv(id_, 0, 1, std::vector<std::string>{"speed"}, out),
               BadRequestError);
  EXPECT_THROW(store_.export_csv(id_, 1, 0, {}, out), BadRequestError);
  EXPECT_TRUE(out.str().empty());
}

// The whole export through export_csv_chunk(), the way the REST API streams it.
std::vector<std::string> chunked_pieces(SessionStore& store, std::int64_t id, double from_t,
                                        double to_t, const std::vector<std::string>& fields,
                                        std::size_t max_bytes) {
  std::vector<std::string> pieces;
  CsvExportCursor cursor;
  bool more = true;
  while (more) {
    std::string piece;
    more = store.export_csv_chunk(id, from_t, to_t, fields, cursor, piece, max_bytes);
    pieces.push_back(std::move(piece));
  }
  return pieces;
}

std::string joined(const std::vector<std::string>& pieces) {
  std::string text;
  for (const auto& p : pieces)
    text += p;
  return text;
}

TEST_F(CsvExportTest, AChunkedExportIsTheSameTextInPiecesOfWholeLines) {
  auto samples = test::synthetic_samples(3000, 1000);
  samples[17].p_m[0] = std::numeric_limits<double>::quiet_NaN();
  samples[2000].t_s = samples[1999].t_s;  // equal times: the cursor must not skip or repeat
  test::write_session_data(store_.path(), id_, samples);
  const double inf = std::numeric_limits<double>::infinity();
  for (const std::vector<std::string>& fields :
       {std::vector<std::string>{}, std::vector<std::string>{"mode", "p"}}) {
    const auto pieces = chunked_pieces(store_, id_, -inf, inf, fields, 8 * 1024);
    EXPECT_GE(pieces.size(), 1u + 3000 / 512) << "the header, then at least a query per piece";
    EXPECT_EQ(pieces.front().find('\n'), pieces.front().size() - 1) << "the header comes alone";
    for (const auto& piece : pieces) {
      if (!piece.empty()) {
        EXPECT_EQ(piece.back(), '\n');
      }
    }
    EXPECT_EQ(joined(pieces), export_text(-inf, inf, fields));
  }
  EXPECT_EQ(joined(chunked_pieces(store_, id_, 0.5, 1.5, {"theta"}, 1)),
            export_text(0.5, 1.5, {"theta"}));
}

TEST_F(CsvExportTest, AChunkedExportChecksTheRequestBeforeItsFirstPiece) {
  CsvExportCursor cursor;
  std::string out;
  EXPECT_THROW(store_.export_csv_chunk(id_ + 1, 0, 1, {}, cursor, out, 1024), NotFoundError);
  EXPECT_THROW(store_.export_csv_chunk(id_, 2, 1, {}, cursor, out, 1024), BadRequestError);
  const std::vector<std::string> bogus{"bogus"};
  EXPECT_THROW(store_.export_csv_chunk(id_, 0, 1, bogus, cursor, out, 1024), BadRequestError);
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(cursor.header_written);
}

TEST_F(CsvExportTest, RowsCommittedWhileAChunkedExportRunsAreIncluded) {
  test::write_session_data(store_.path(), id_, test::synthetic_samples(1000, 1000));
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::string> p{"p"};
  CsvExportCursor cursor;
  std::string text;
  ASSERT_TRUE(store_.export_csv_chunk(id_, -inf, inf, p, cursor, text, 4096));  // header
  ASSERT_TRUE(store_.export_csv_chunk(id_, -inf, inf, p, cursor, text, 4096));
  test::write_session_data(store_.path(), id_, test::synthetic_samples(500, 1000, 1000));
  while (store_.export_csv_chunk(id_, -inf, inf, p, cursor, text, 4096)) {
  }
  EXPECT_EQ(text, export_text(-inf, inf, {"p"}));
  EXPECT_EQ(lines_of(text).size(), 1u + 1500);
}

}  // namespace
}  // namespace krhr::store
