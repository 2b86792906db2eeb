"""The handover framework: interfaces, state machines, controllers, runner and trace; no physics engine."""
