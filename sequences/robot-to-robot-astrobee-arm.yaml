# robot-to-robot with Astrobee's arm: the shipped sequence, exported by 'handover export --task robot-to-robot --arm astrobee'.
# It deploys and stows the arm: run it with 'handover run --arm astrobee --sequence FILE' (docs/arm.md).
sequence: robot-to-robot
description: the giving robot fetches the object and hands it to the receiving robot
task: robot-to-robot
phases:
  - phase: approach
    description: approach
    children:
      - state: deploy_arm
        description: deploy the arm from its bay
        actions: [deploy_arm]
        exits:
          - {guard: arm_deployed, target: open_gripper}
      - state: open_gripper
        description: open the gripper
        actions: [open_gripper]
        exits:
          - {guard: gripper_open, target: move_to_object}
      - state: move_to_object
        description: move to the object
        actions:
          - move_to: {target: object}
        exits:
          - {guard: arrived, target: grasp_object}
        timeout: {seconds: 60.0, target: aborted}
      - state: grasp_object
        description: grasp the object
        actions: [close_gripper]
        exits:
          - {guard: grasp_held, target: move_to_handover}
          - guard: missed_within_reach
            target: back_off
            emit: [grasp_missed]
            retry: {counter: fetch, limit: 3, exhausted: aborted}
          - guard: closed_empty
            target: aborted
            emit: [grasp_missed, object_out_of_reach]
      - state: back_off
        description: back off to the pre-grasp pose, following the object
        actions:
          - follow_object: {target: pregrasp}
        exits:
          - guard: object_out_of_reach
            target: aborted
            emit: [object_out_of_reach]
          - {guard: arrived_holding, target: move_to_handover}
          - {guard: arrived_empty, target: reopen_gripper}
        timeout: {seconds: 60.0, target: aborted}
      - state: reopen_gripper
        description: open the gripper, still following the object
        actions: [open_gripper]
        exits:
          - guard: object_out_of_reach
            target: aborted
            emit: [object_out_of_reach]
          - {guard: gripper_open, target: close_in}
        timeout: {seconds: 60.0, target: aborted}
      - state: close_in
        description: close in on the object as it drifts
        actions:
          - follow_object: {target: object}
        exits:
          - guard: object_out_of_reach
            target: aborted
            emit: [object_out_of_reach]
          - {guard: arrived, target: grasp_object}
        timeout: {seconds: 60.0, target: aborted}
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
        description: 'wait for the receiver: end-effector speed above alpha while gripping, or its grasp
          confirmed'
        exits:
          - {guard: receiver_pulling, target: release}
          - {guard: peer_grasp_confirmed, target: release}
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
