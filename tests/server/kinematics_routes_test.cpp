// GET /api/kinematics/bodies: the review page's way to draw a recorded instant. Checked against
// the live state: the same theta gives the same bodies and pose as the control thread computed.
#include <gtest/gtest.h>

#include <sstream>

#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::server {
namespace {

using nlohmann::json;
using test::http_request;

double max_difference(const json& a, const json& b) {
  if (a.is_number()) return std::abs(a.get<double>() - b.get<double>());
  double m = 0;
  if (a.is_array()) {
    EXPECT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
      m = std::max(m, max_difference(a[i], b[i]));
  } else if (a.is_object()) {
    for (const auto& [key, value] : a.items())
      m = std::max(m, max_difference(value, b.at(key)));
  }
  return m;
}

TEST(KinematicsRoutes, RecomputesTheBodiesOfARecordedTheta) {
  test::LiveStation live;
  test::WsClient c(live.port());
  ASSERT_EQ(c.connect("/ws"), 101);
  const auto state = c.read_type("state");
  ASSERT_TRUE(state);
  std::ostringstream theta;
  theta.precision(17);
  for (std::size_t j = 0; j < 9; ++j)
    theta << (j ? "," : "") << (*state)["joints"]["theta"][j].get<double>();
  const auto r =
      http_request(live.port(), http::verb::get, "/api/kinematics/bodies?theta=" + theta.str());
  ASSERT_EQ(r.status, 200) << r.body;
  const json body = r.json();
  EXPECT_LT(max_difference((*state)["bodies"], body["bodies"]), 1e-9);
  EXPECT_LT(max_difference((*state)["pose"]["p"], body["pose"]["p"]), 1e-9);
  EXPECT_LT(max_difference((*state)["gripper"], body["gripper"]), 1e-9);
  EXPECT_TRUE(body["valid"]);
}

TEST(KinematicsRoutes, RefusesAMalformedThetaNamingIt) {
  test::LiveStation live;
  for (const std::string bad :
       {"", "1,2,3", "0,0,0,0,0,0,0,0,x", "0,0,0,0,0,0,0,0,0,0", "nan,0,0,0,0,0,0,0,0"}) {
    const auto r =
        http_request(live.port(), http::verb::get, "/api/kinematics/bodies?theta=" + bad);
    EXPECT_EQ(r.status, 400) << bad;
    EXPECT_EQ(r.json()["field"], "theta") << bad;
  }
}

}  // namespace
}  // namespace krhr::server
