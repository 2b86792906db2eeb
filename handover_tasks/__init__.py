"""The paper's handovers: sequences, behaviors, participants, tasks and the ``handover`` command."""
