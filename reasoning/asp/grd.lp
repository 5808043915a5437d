% The grounded extension (Dung 1995, Def. 20) as the least model of a positive
% program: X is in when each of its K attackers is defeated.  The #count
% aggregate is monotone in defeated/1, so this is a least fixpoint that the
% grounder/solver computes without guessing (exactly one answer set).
n_attackers(X, K) :- arg(X), K = #count { Y : att(Y, X) }.
in(X) :- n_attackers(X, K), #count { Y : att(Y, X), defeated(Y) } >= K.
defeated(X) :- in(Y), att(Y, X).
