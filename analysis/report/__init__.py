"""The campaign report (:mod:`.campaign`), its figures (:mod:`.figures`) and the Markdown helpers every
report uses (:mod:`.markdown`)."""
