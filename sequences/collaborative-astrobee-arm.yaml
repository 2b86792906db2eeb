# collaborative with Astrobee's arm: the shipped sequence, exported by 'handover export --task collaborative --arm astrobee'.
# It deploys and stows the arm: run it with 'handover run --arm astrobee --sequence FILE' (docs/arm.md).
sequence: collaborative
description: the person hands the object to the robot, and the robot hands it back
task: collaborative
phases:
  - phase: receive
    description: human-to-robot
    children:
      - phase: approach
        description: approach
        children:
          - state: deploy_arm
            description: deploy the arm from its bay
            actions: [deploy_arm]
            exits:
              - {guard: arm_deployed, target: open_gripper}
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
              - {guard: signalled, target: wait_for_object}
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
              - {guard: arrived_holding, target: give}
              - {guard: arrived, target: stow_arm}
            timeout: {seconds: 60.0, target: aborted}
          - state: stow_arm
            description: stow the arm in its bay
            actions: [stow_arm]
            exits:
              - {guard: arm_stowed, target: done}
  - phase: give
    description: robot-to-human
    children:
      - phase: approach
        description: approach
        children:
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
              - {guard: signalled, target: wait_for_receiver}
          - state: wait_for_receiver
            description: 'wait for the receiver: end-effector speed above alpha while gripping'
            exits:
              - {guard: receiver_pulling, target: release}
            timeout: {seconds: 20.0, target: retraction}
          - state: release
            description: open the gripper (release)
            actions: [release]
            exits:
              - {guard: gripper_open, target: retraction}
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
              - {guard: arrived, target: stow_arm}
            timeout: {seconds: 60.0, target: aborted}
          - state: stow_arm
            description: stow the arm in its bay
            actions: [stow_arm]
            exits:
              - {guard: arm_stowed, target: done}
terminals: {done: finished, aborted: aborted}
