# krhr_canopen: the CANopen master side (CiA 301 NMT, SYNC, SDO client, PDO set-up, EMCY,
# heartbeat; CiA 402 drive proxy), the per-cycle drive exchange and the bus plan.
add_library(krhr_canopen STATIC
  bring_up.cpp
  bus_plan.cpp
  cia402_drive.cpp
  drive_check.cpp
  drive_scan.cpp
  drive_set.cpp
  emcy.cpp
  nmt.cpp
  pdo_config.cpp
  sdo_abort.cpp
  sdo_client.cpp
  sdo_transfer.cpp
  shut_down.cpp
  verified_write.cpp
)
target_include_directories(krhr_canopen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr_canopen PUBLIC krhr_can krhr_drives_config PRIVATE krhr_build_flags)
