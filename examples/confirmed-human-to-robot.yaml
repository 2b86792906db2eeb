# The worked example of docs/declaring.md: the paper's human-to-robot handover with
# a confirmation step and a reminder. confirmed_handover.py declares the same in Python.
#
#   handover check examples/confirmed-human-to-robot.yaml
#   handover run --sequence examples/confirmed-human-to-robot.yaml [--backend mujoco]
#   handover diagram --sequence examples/confirmed-human-to-robot.yaml --format png --out d.png
sequence: confirmed-human-to-robot
description: human-to-robot with a confirmed grasp and one reminder
task: human-to-robot                  # its scene, targets, success criterion and person
catalog: confirm_primitives:CATALOG   # the built-in primitives plus grasp_steady
phases:
  - phase: approach
    children:
      - state: open_gripper
        actions: [open_gripper]
        exits:
          - {guard: gripper_open, target: move_to_handover}
      - state: move_to_handover
        actions:
          - move_to: {target: handover}
        exits:
          - {guard: arrived, target: transfer}   # a phase: entered at its first state
  - phase: transfer
    children:
      - state: activate_ic
        actions: [impedance_on]
        exits:
          - {guard: ic_on, target: signal}
      - state: signal
        actions: [signal]
        exits:
          - {guard: signalled, target: wait_for_object}
      - state: wait_for_object
        exits:
          - {guard: object_placed, target: close_gripper}
        timeout: {seconds: 20.0, target: remind}       # the person is slow: remind them
      - state: close_gripper
        actions: [close_gripper]
        exits:
          - {guard: gripper_closed, target: check_grasp}
      - state: check_grasp
        exits:
          - {guard: grasp_ok, target: confirm_grasp}
          - guard: grasp_failed
            target: reopen_gripper
            emit: [grasp_failed]
            retry: {counter: grasp, limit: 3, exhausted: retraction}
      - state: confirm_grasp                  # new: dim the light ("I have it"), hold still
        actions:
          - signal: {level: 0.3}
        exits:
          - guard:
              grasp_steady: {seconds: 0.5}   # the user's own guard, from the catalog above
            target: retraction
            emit: [grasp_ok]
          - guard: grasp_failed              # it slipped out: the same retry as a failed check
            target: reopen_gripper
            emit: [grasp_failed]
            retry: {counter: grasp, limit: 3, exhausted: retraction}
      - state: reopen_gripper
        actions: [open_gripper, signal_off]
        exits:
          - {guard: gripper_open, target: signal}
      - state: remind                         # new: light off for a second, then signal again, once
        actions: [signal_off]
        exits:
          - guard:
              elapsed: {seconds: 1.0}
            target: signal
            retry: {counter: reminders, limit: 1, exhausted: retraction}
  - phase: retraction
    children:
      - state: deactivate_ic
        actions: [impedance_off, signal_off]
        exits:
          - {guard: ic_off, target: move_away}
      - state: move_away
        actions:
          - move_to: {target: retreat}
        exits:
          - {guard: arrived, target: done}
terminals: {done: finished}
