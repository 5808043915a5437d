% Stable: S defeats every argument outside S (with baf_admissible.lp).
:- arg(X), not in(X), not defeated(X).
