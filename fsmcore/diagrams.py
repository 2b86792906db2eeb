"""State diagrams of compiled sequences, drawn by the ``transitions`` library.

Both formats are text and need no system binary: Mermaid (``graph_engine =
"mermaid"``) and Graphviz DOT (``graph_engine = "graphviz"``, through the
``graphviz`` Python package; rendering DOT to an image needs Graphviz's ``dot``).
The engine is always named explicitly, since the library otherwise falls back
silently.
"""

from __future__ import annotations

import enum

from fsmcore.machine import CompiledSequence


class DiagramFormat(enum.StrEnum):
    """Text formats of a state diagram, with their file suffixes."""

    MERMAID = "mermaid"
    DOT = "dot"

    @property
    def suffix(self) -> str:
        """The file name suffix of the format."""
        return ".mmd" if self is DiagramFormat.MERMAID else ".dot"


def diagram(sequence: CompiledSequence, form: DiagramFormat) -> str:
    """The diagram of ``sequence`` as text, ending with a newline."""
    if form is DiagramFormat.MERMAID:
        text = str(sequence.graph_machine("mermaid").get_graph().draw(None))
    else:
        text = str(sequence.graph_machine("graphviz").get_graph().source)
    return text.rstrip("\n") + "\n"
