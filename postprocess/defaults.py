"""The measurement's defaults, in one place (docs/measurements.md): every compute object, the API
and the command line take them from here."""

# base contacts per bin and per half of the heap: the paper's "at least 12 neighbouring particles
# ... averaged over the left and the right half" (Section 3)
MIN_PER_BIN = 12
# the heights, as fractions of the heap's height h, between which each flank is fitted by a line
FLANK_WINDOW = (0.2, 0.8)
