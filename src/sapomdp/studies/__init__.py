"""Within-subject user studies: a protocol of assistance conditions (:mod:`.protocol`), their
counterbalanced orders (:mod:`.counterbalancing`), each participant's trials
(:mod:`.schedule`), run and resumed (:mod:`.runner`) by a simulated operator or a person at the
teleop controls (:mod:`.drivers`, :mod:`.person`), workload questionnaires
(:mod:`.questionnaire`), the study directory's ``manifest.json`` (:mod:`.manifest`), and the
analysis, plots and report (:mod:`.analysis`, :mod:`.plots`, :mod:`.report`)."""
