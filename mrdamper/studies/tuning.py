"""The tuning search's default sizes, in a module of their own so that the
command line shows them without importing the numerical libraries
(:func:`mrdamper.studies.tracking.tune` runs the search)."""

#: Runs of the tuning's global stage. Over whole periods the square wave's
#: score is flat, 271.5 N, wherever the law sits at Imax while F and Fc
#: agree in sign (a plateau over much of the search box): the best of 16
#: Latin-hypercube points lies on it for seeds 0 and 2 and the local stage
#: cannot leave it, while 32 points reach the high-gain basin (225.7-225.9 N)
#: for seeds 0-3 (measured).
GLOBAL_POINTS = 32

#: New runs of the local stage (Nelder-Mead), exactly.
LOCAL_EVALUATIONS = 24
