% c-admissibility as the thesis (§2.2.2) defines it: conflict-free and
% defending w.r.t. the direct attacks, and closed for the support relation.
conflict(X,Y) :- att(X,Y).
defeat(X,Y)   :- att(X,Y).
:- in(X), support(X,Y), not in(Y).
