% Stable extensions (Dung 1995, Def. 12), on top of cf.lp:
% every argument outside the set is attacked by it.
defeated(X) :- in(Y), att(Y, X).
:- arg(X), not in(X), not defeated(X).
