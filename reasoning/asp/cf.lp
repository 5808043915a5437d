% Conflict-free sets (Dung 1995): guess a subset of the arguments,
% and reject it if it contains both ends of an attack.
{ in(X) } :- arg(X).
:- in(X), in(Y), att(X, Y).
