% Bipolar complex attacks (Cayrol & Lagasquie-Schiex 2005 Def. 3; 2013 §3.3).
% Input facts: arg(X). att(X,Y). support(X,Y).
% Output: supstar(X,Y)  -- Y is reachable from X by zero or more supports;
%         catt(X,Y)     -- R_att closed under supported and secondary attacks.

% Reflexive-transitive closure of the support relation.
supstar(X,X) :- arg(X).
supstar(X,Z) :- support(X,Y), supstar(Y,Z).

% Supported attack  X sup* U, U att V; secondary attack  U att V, V sup* Y.
% Their fixpoint is  sup* o att o sup*.
catt(X,Y) :- supstar(X,U), att(U,V), supstar(V,Y).
