// The spec of a fault to rehearse (--sim-fault SPEC, the WebSocket command sim_fault): every
// form, against the default drive plan (can0..can2, nodes 1..3), and the errors.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "control/config/drives_config.hpp"
#include "control/sim/sim_fault.hpp"

namespace {

using krhr::sim::parse_sim_fault;
using krhr::sim::SimFault;
using krhr::sim::SimFaultKind;

const krhr::config::DrivesConfig kPlan;  // three buses can0..can2, nodes 1..3

std::string error_of(const std::string& spec) {
  try {
    (void)parse_sim_fault(spec, kPlan);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(SimFaultSpec, ADriveEmcyNamesBusNodeAndJointAndItsTime) {
  const SimFault f = parse_sim_fault("drive:can1:2:emcy@3.0", kPlan);
  EXPECT_EQ(f.kind, SimFaultKind::kDriveEmcy);
  EXPECT_EQ(f.bus, 1);
  EXPECT_EQ(f.node, 2);
  EXPECT_EQ(f.joint, 4);  // th_22
  EXPECT_DOUBLE_EQ(f.at_s, 3.0);
  EXPECT_DOUBLE_EQ(f.duration_s, 0.0);  // a transient: the drive's fault stays latched
  EXPECT_EQ(f.where_view(), "can1 node 2 (th_22)");
  EXPECT_EQ(krhr::sim::describe(f),
            "EMCY 0x2310 (continuous overcurrent, CiA 402 fault) on can1 node 2 (th_22) at t = "
            "3.000 s");
}

TEST(SimFaultSpec, SilentBusOffAndTheirDurations) {
  const SimFault s = parse_sim_fault("silent:can0:3@2.5", kPlan);
  EXPECT_EQ(s.kind, SimFaultKind::kSilent);
  EXPECT_EQ(s.joint, 2);
  EXPECT_DOUBLE_EQ(s.at_s, 2.5);
  EXPECT_DOUBLE_EQ(s.duration_s, krhr::sim::kSilenceDuration_s);
  EXPECT_EQ(s.where_view(), "can0 node 3 (th_13)");

  const SimFault b = parse_sim_fault("busoff:can2@4", kPlan);
  EXPECT_EQ(b.kind, SimFaultKind::kBusOff);
  EXPECT_EQ(b.bus, 2);
  EXPECT_EQ(b.node, 0);
  EXPECT_EQ(b.joint, -1);
  EXPECT_DOUBLE_EQ(b.at_s, 4.0);
  EXPECT_DOUBLE_EQ(b.duration_s, krhr::sim::kBusOffDuration_s);
  EXPECT_EQ(b.where_view(), "can2");
}

TEST(SimFaultSpec, WithoutATimeItBeginsAtOnce) {
  EXPECT_LT(parse_sim_fault("busoff:can0", kPlan).at_s, 0);
  EXPECT_LT(parse_sim_fault("drive:can2:3:emcy", kPlan).at_s, 0);
  EXPECT_DOUBLE_EQ(parse_sim_fault("busoff:can0@0", kPlan).at_s, 0.0);
}

TEST(SimFaultSpec, EncoderNoiseAndTorqueSaturationTakeAnOptionalDrive) {
  const SimFault n = parse_sim_fault("encoder_noise", kPlan);
  EXPECT_EQ(n.kind, SimFaultKind::kEncoderNoise);
  EXPECT_EQ(n.joint, 0);
  EXPECT_EQ(n.where_view(), "can0 node 1 (th_11)");
  EXPECT_LT(n.at_s, 0);
  EXPECT_DOUBLE_EQ(n.duration_s, krhr::sim::kEncoderNoiseDuration_s);

  const SimFault t = parse_sim_fault("torque_saturation", kPlan);
  EXPECT_EQ(t.kind, SimFaultKind::kTorqueSaturation);
  EXPECT_EQ(t.joint, 1);
  EXPECT_EQ(t.where_view(), "can0 node 2 (th_12)");

  const SimFault n2 = parse_sim_fault("encoder_noise:can2:1@2", kPlan);
  EXPECT_EQ(n2.joint, 6);
  EXPECT_DOUBLE_EQ(n2.at_s, 2.0);
  const SimFault t2 = parse_sim_fault("torque_saturation@1.5", kPlan);
  EXPECT_EQ(t2.joint, 1);
  EXPECT_DOUBLE_EQ(t2.at_s, 1.5);
  EXPECT_DOUBLE_EQ(t2.duration_s, krhr::sim::kTorqueSaturationDuration_s);
}

TEST(SimFaultSpec, NodesAreThoseConfiguredOnTheBus) {
  krhr::config::DrivesConfig plan;
  plan.buses = {{"left", 1'000'000, {7, 9}}, {"right", 1'000'000, {4}}};
  const SimFault f = parse_sim_fault("drive:right:4:emcy", plan);
  EXPECT_EQ(f.joint, 2);
  EXPECT_EQ(f.where_view(), "right node 4 (th_13)");
  EXPECT_NE(error_of("x").find("allowed"), std::string::npos);
  try {
    (void)parse_sim_fault("silent:left:8", plan);
    FAIL() << "node 8 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("node 8 is not on left (nodes: 7, 9)"), std::string::npos)
        << e.what();
  }
}

TEST(SimFaultSpec, ErrorsNameWhatIsWrongAndListTheAllowedForms) {
  const std::string forms(krhr::sim::sim_fault_forms());
  struct Bad {
    const char* spec;
    const char* says;
  };
  for (const Bad& b : {
           Bad{"", "empty"},
           Bad{"fire:can0", "unknown kind 'fire'"},
           Bad{":can0", "the kind is missing"},
           Bad{"drive:can9:2:emcy", "unknown bus 'can9' (buses: can0, can1, can2)"},
           Bad{"drive::2:emcy", "the bus is missing"},
           Bad{"drive:can1:4:emcy", "node 4 is not on can1 (nodes: 1, 2, 3)"},
           Bad{"drive:can1:x:emcy", "the node must be a node id of can1 (1, 2, 3), not 'x'"},
           Bad{"drive:can1:2:smoke", "unknown drive fault 'smoke' (allowed: emcy"},
           Bad{"drive:can1:2", "drive takes the form drive:<bus>:<node>:emcy[@t] (2 fields given)"},
           Bad{"silent:can0", "silent takes the form silent:<bus>:<node>[@t] (1 field given)"},
           Bad{"busoff:can0:1", "busoff takes the form busoff:<bus>[@t]"},
           Bad{"busoff", "busoff takes the form busoff:<bus>[@t] (0 fields given)"},
           Bad{"encoder_noise:can0", "encoder_noise takes the form"},
           Bad{"busoff:can0@", "the time after '@' must be seconds after the start"},
           Bad{"busoff:can0@-1", "not '-1'"},
           Bad{"busoff:can0@nan", "not 'nan'"},
           Bad{"busoff:can0@1e9", "0 to 1e6"},
           Bad{"busoff:can0@2s", "not '2s'"},
       }) {
    const std::string e = error_of(b.spec);
    EXPECT_NE(e.find(b.says), std::string::npos) << b.spec << ": " << e;
    EXPECT_NE(e.find("sim fault '" + std::string(b.spec) + "'"), std::string::npos) << e;
    EXPECT_NE(e.find(forms), std::string::npos) << b.spec << ": " << e;
  }
}

}  // namespace
