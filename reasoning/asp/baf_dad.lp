% d-admissibility (Cayrol & Lagasquie-Schiex 2005 Def. 6): conflict-freeness
% and defence both use the closed attack relation catt/2 of baf_closure.lp.
conflict(X,Y) :- catt(X,Y).
defeat(X,Y)   :- catt(X,Y).
