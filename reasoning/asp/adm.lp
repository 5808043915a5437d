% Admissible sets (Dung 1995, Def. 6), on top of cf.lp:
% every attacker of a member is attacked by the set.
defeated(X) :- in(Y), att(Y, X).          % X ∈ S⁺
:- in(X), att(Y, X), not defeated(Y).     % an undefended member
