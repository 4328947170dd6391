"""Tables: one run's tidy tables (:mod:`.per_run`, its energy books :mod:`.energy_books`), the campaign's
aggregate (:mod:`.aggregate`), and the findings (:mod:`.findings`: the one place the findings' ratios are
computed)."""
