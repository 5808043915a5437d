% Range S ∪ S⁺ of the guessed set, on top of cf.lp (+ adm.lp + com.lp for
% semi-stable, Caminada 2006; cf.lp alone for stage, Verheij 1996).
% With --heuristic=Domain --enum-mode=domRec the enumerated answer sets have
% ⊆-maximal range; domRec records each range once, so the engine enumerates
% the sets of one maximal range in a second pass (see engine.py).
in_range(X) :- in(X).
in_range(X) :- in(Y), att(Y, X).
#heuristic in_range(X) : arg(X). [1, true]
