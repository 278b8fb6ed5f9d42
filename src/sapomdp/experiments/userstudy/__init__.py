"""Within-subject user studies: a protocol of assistance conditions (:mod:`.protocol`), their
counterbalanced orders (:mod:`.counterbalancing`), each participant's trials (:mod:`.schedule`),
run by a simulated operator or a person at the teleop controls (:mod:`.runner`,
:mod:`.person`), workload questionnaires (:mod:`.questionnaire`), the study directory's
``manifest.json`` (:mod:`.manifest`), and the analysis, plots and report (:mod:`.analysis`,
:mod:`.plots`, :mod:`.report`)."""
