"""heapdip post-processing: reads run directories of the data contract and measures them.

Layers (docs/ARCHITECTURE.md): :mod:`postprocess.contract` reads and writes run directories
(stdlib + numpy only, importable under YADE's Python); the compute objects
(:mod:`.surface`, :mod:`.repose`, :mod:`.pressure`, :mod:`.balance`) measure a run;
:mod:`.summary` and :mod:`.compare` combine them; :mod:`.plot` draws; :mod:`.cli` is the command line.
"""
__version__ = "0.1.0"
