% s-admissibility (Cayrol & Lagasquie-Schiex 2005 Defs. 5, 7): S is safe --
% no argument Z is attacked by S (catt) while being in S or supported by S --
% and S defends its elements against catt.  Safety is the pairwise conflict
% "X attacks Z and Y sup* Z" (catt is closed under supported attacks).
conflict(X,Y) :- catt(X,Z), supstar(Y,Z).
defeat(X,Y)   :- catt(X,Y).
