% Preferred: subset-maximal admissible sets.  Run with
% --heuristic=Domain --enum-mode=domRec so that every model is maximal in in/1.
#heuristic in(X) : arg(X). [1,true]
