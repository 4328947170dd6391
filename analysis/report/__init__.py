"""The campaign report (:mod:`.campaign`), its figures (:mod:`.figures`), the Markdown helpers every
report uses (:mod:`.markdown`) and every study report's stamp and cost section (:mod:`.stamp`)."""
