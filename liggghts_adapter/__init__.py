"""heapdip's LIGGGHTS adapter, the round-particle baseline (docs/liggghts.md), in the shape of an
ASE calculator: ``heap.LiggghtsHeap`` writes the deck's variables (``command``), runs LIGGGHTS on
``liggghts_inputs/heap.in`` with a progress line (``execute``), and reads its output into a run
directory of the data contract (``read``, by the readers of ``read``: one per file).

``python -m liggghts_adapter run N OUT NP [-var NAME VALUE ...]`` builds one heap (what
``tools/liggghts_heap.sh`` runs after checking its arguments); ``python -m liggghts_adapter
convert RAW OUT`` converts a finished deck's output alone. numpy only.
"""
