"""Set-up of the runs: the configuration (:mod:`.schema` its defaults and errors, :mod:`.checks` the checks
before any job, :mod:`.config` block sizes, friction cases and the one stable-step formula
:func:`.config.stable_dt`, :mod:`.specs` the findings' cases and thresholds), the block geometry
(:mod:`.geometry`) and templates (:mod:`.templates`), the deck registry (:mod:`.deck_registry`,
:mod:`.deck_param`) and the deck jobs (:mod:`.jobs`)."""
