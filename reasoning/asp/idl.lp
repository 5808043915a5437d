% Ideal extension (Dung, Mancarella & Toni 2007), on top of cf.lp + adm.lp,
% given facts cred(X) for the credulously preferred-accepted arguments (the
% brave consequences of cf.lp + adm.lp).  Restrict admissible sets to
%   Ψ = { X | cred(X), no attacker of X is cred }                (Dunne 2009);
% every admissible subset of Ψ lies in every preferred extension, and their
% union is admissible, so the brave consequences of this program (union of all
% its answer sets) are the ideal extension.
#defined cred/1.
attacked_by_cred(X) :- att(Y, X), cred(Y).
:- in(X), not cred(X).
:- in(X), attacked_by_cred(X).
