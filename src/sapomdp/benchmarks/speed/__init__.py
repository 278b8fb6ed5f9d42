"""``sapomdp bench``: planning speed and decision quality, sapomdp against pomdp-py, in one run.

Measured side by side (see BENCHMARKS.md for a recorded run), one module each:

a. POMCP simulations per second on Tiger — sapomdp's compiled (numba) and reference (Python)
   backends and pomdp-py's POMCP, same depth, discount, UCB constant and simulation count;
b. the same on the 3-object shared-autonomy POMDP (pomdp-py planning in our model, wrapped by
   :mod:`sapomdp.benchmarks.speed.pomdp_py_models`), and simulations inside one 0.1 s decision
   (a and b: :mod:`.simulation_rates`);
c. decision quality at a fixed 0.1 s per decision: mean discounted return (the SAPOMDP reward
   toward the operator's true goal, γ of the model) and success over seeded closed-loop episodes
   (:mod:`.decision_quality`, over :mod:`.closed_loop` and :mod:`.model_episode` runs);
d. goal-belief update time (``GoalBeliefUpdater.update``) for 3, 100 and 10 000 goals
   (:mod:`.belief_update`);
e. PBVI time to bring Tiger's lower bound within 0.01 of 19.37, the toolkit's solver
   (:mod:`.pbvi`);
f. the closed loop's real-time factor (simulated s per wall s) per arm backend available
   (:mod:`.real_time_factor`);

plus the kernels' first-call compile time (fresh numba cache, in a subprocess) and their load
time from the cache (:mod:`.compile_timer`), and the machine they ran on (:mod:`.machine`).
:func:`.run.run_bench` runs them all; :func:`.markdown.markdown` renders the tables. Timings are
wall-clock medians and depend on what else runs on the machine.
"""
