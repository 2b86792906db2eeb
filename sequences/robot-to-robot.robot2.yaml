# robot-to-robot: the shipped sequence of the partner robot robot2, exported by 'handover export --all'.
# It names no task: it runs beside the first robot's machine (HandoverRun.partner_sequence,
# docs/robot_to_robot.md); docs/declaring.md describes every key.
sequence: robot-to-robot-receiver
description: the receiving robot takes the object from the giving robot, checks its grasp and pulls it
  away
phases:
  - phase: approach
    description: approach
    children:
      - state: open_gripper
        description: open the gripper (intent to receive)
        actions: [open_gripper]
        exits:
          - {guard: gripper_open, target: move_to_handover}
      - state: move_to_handover
        description: move to the handover location
        actions:
          - move_to: {target: handover}
        exits:
          - {guard: arrived, target: transfer}
        timeout: {seconds: 60.0, target: aborted}
  - phase: transfer
    description: transfer
    children:
      - state: activate_ic
        description: switch impedance control on
        actions: [impedance_on]
        exits:
          - {guard: ic_on, target: signal}
      - state: signal
        description: signal the person (flashlight)
        actions: [signal]
        exits:
          - {guard: signalled, target: wait_for_giver}
      - state: wait_for_giver
        description: wait for the giving robot's signal
        exits:
          - {guard: peer_signalled, target: wait_for_object}
      - state: wait_for_object
        description: detect the object placed in the end-effector
        exits:
          - {guard: object_placed, target: close_gripper}
        timeout: {seconds: 20.0, target: retraction}
      - state: close_gripper
        description: close the gripper
        actions: [close_gripper]
        exits:
          - {guard: gripper_closed, target: check_grasp}
      - state: check_grasp
        description: 'check the grasp: aperture above beta'
        exits:
          - guard: grasp_ok
            target: retraction
            emit: [grasp_ok]
          - guard: grasp_failed
            target: reopen_gripper
            emit: [grasp_failed]
            retry: {counter: grasp, limit: 3, exhausted: retraction}
      - state: reopen_gripper
        description: re-open the gripper after a failed grasp
        actions: [open_gripper, signal_off]
        exits:
          - {guard: gripper_open, target: signal}
  - phase: retraction
    description: retraction
    children:
      - state: deactivate_ic
        description: switch impedance control off
        actions: [impedance_off, signal_off]
        exits:
          - {guard: ic_off, target: move_away}
      - state: move_away
        description: move away
        actions:
          - move_to: {target: retreat}
        exits:
          - {guard: arrived, target: done}
        timeout: {seconds: 60.0, target: aborted}
terminals: {done: finished, aborted: aborted}
