% Preferred extensions (Dung 1995, Def. 7), on top of cf.lp + adm.lp:
% with --heuristic=Domain --enum-mode=domRec clasp makes in/1 true whenever it
% can, and enumerates exactly the answer sets whose in/1 atoms are ⊆-maximal.
#heuristic in(X) : arg(X). [1, true]
