"""One module per physical effect; each term returns the generalised force vector
``[F_b (3), M_b (3), Q (2N)]`` in the body frame about the c.v. (Eq. 3's right-hand side)."""
