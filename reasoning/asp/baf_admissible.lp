% Guess a set S (in/1) that is conflict-free w.r.t. conflict/2 and defends
% each member against defeat/2 (the notion-specific file defines both).
{ in(X) } :- arg(X).
:- in(X), in(Y), conflict(X,Y).

% defeated(X): some member of S defeats X.
defeated(X) :- in(Y), defeat(Y,X).
% Every defeater of a member is itself defeated by S.
:- in(X), defeat(Y,X), not defeated(Y).
