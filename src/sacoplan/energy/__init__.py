"""Second domain: energy activation thresholds computed on the ground, lightweight onboard plan
adaptation (Pralet et al., IWPSS 2021).

The ground sends synthetic TCs (``TC_CU_ACQ+`` / ``TC_CU_DL+``) carrying energy thresholds; the
onboard loop expands them into basic TCs with the same decision rules the ground used, cancelling
optional activities when the pessimistic energy projection misses their threshold.
"""
