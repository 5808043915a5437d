% Complete extensions (Dung 1995, Def. 23), on top of cf.lp + adm.lp:
% every argument the set defends is in it.
undefended(X) :- att(Y, X), not defeated(Y).
:- arg(X), not in(X), not undefended(X).
