# Seven more simulated robots beside the default one (`s1`): each its own bridge and sim process pair, all
# served by one CORTEX, ROSCO and behavior library (docs/architecture.md, "Several robots"). Over the defaults:
#   MIRA_CONFIG=configs/fleet.yaml .venv/bin/mira bench e2e --robots 8 --fake-llm-ms 300
# Ports 8750-8819, ten per robot: bridge control, motion UDP, state UDP, sim, sim command UDP.
services:
  robots:
    r2:
      bridge: {port: 8750}
      bridge_motion_udp: {port: 8751}
      bridge_state_udp: {port: 8752}
      sim: {port: 8753}
      sim_command_udp: {port: 8754}
    r3:
      bridge: {port: 8760}
      bridge_motion_udp: {port: 8761}
      bridge_state_udp: {port: 8762}
      sim: {port: 8763}
      sim_command_udp: {port: 8764}
    r4:
      bridge: {port: 8770}
      bridge_motion_udp: {port: 8771}
      bridge_state_udp: {port: 8772}
      sim: {port: 8773}
      sim_command_udp: {port: 8774}
    r5:
      bridge: {port: 8780}
      bridge_motion_udp: {port: 8781}
      bridge_state_udp: {port: 8782}
      sim: {port: 8783}
      sim_command_udp: {port: 8784}
    r6:
      bridge: {port: 8790}
      bridge_motion_udp: {port: 8791}
      bridge_state_udp: {port: 8792}
      sim: {port: 8793}
      sim_command_udp: {port: 8794}
    r7:
      bridge: {port: 8800}
      bridge_motion_udp: {port: 8801}
      bridge_state_udp: {port: 8802}
      sim: {port: 8803}
      sim_command_udp: {port: 8804}
    r8:
      bridge: {port: 8810}
      bridge_motion_udp: {port: 8811}
      bridge_state_udp: {port: 8812}
      sim: {port: 8813}
      sim_command_udp: {port: 8814}
