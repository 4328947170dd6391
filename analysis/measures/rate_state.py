"""Rate-and-state friction: closed forms of the law of `tangential rate_state`
(docs/commands/tangential_model_rate_state.md), written from the equations, not from the C++.

    psi     = mu0 + b ln(v0 theta / dc)
    mu      = a asinh(v / (2 v0) exp(psi / a))          (regularised; capped at mu_max)
    mu_log  = mu0 + a ln(v / v0) + b ln(v0 theta / dc)  (Dieterich-Ruina form)
    dtheta/dt = (dc - v theta) / (dc + v tc)            (tc = 0: aging law; tc > 0: slip-time law)

At constant v: theta(t) = dc/v + (theta0 - dc/v) exp(-t / tau), tau = tc + dc/v.
Steady state: theta_ss = dc / v, mu_ss,log = mu0 + (a - b) ln(v / v0).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RateState:
    mu0: float = 0.872      # Lishman, Sammonds & Feltham (2011)
    a: float = 0.310        # direct effect, same source
    b: float = 0.382        # evolution effect, same source
    v0: float = 1e-3        # [m/s] reference speed (config choice)
    dc: float = 1e-5        # [m] critical slip (config choice)
    tc: float = 0.0         # [s] critical slip time; 0 = aging law
    mu_max: float = 1e300   # upper bound
    v_init: float = 1e-6    # [m/s] floor of the first slip speed for a new contact's state

    def psi(self, theta):
        return self.mu0 + self.b * np.log(self.v0 * np.asarray(theta, float) / self.dc)

    def mu(self, v, theta):
        x = np.asarray(v, float) / (2 * self.v0) * np.exp(self.psi(theta) / self.a)
        return np.minimum(self.a * np.arcsinh(x), self.mu_max)

    def mu_log(self, v, theta):
        return self.mu0 + self.a * np.log(np.asarray(v, float) / self.v0) + self.b * np.log(self.v0 * np.asarray(theta, float) / self.dc)

    def theta_ss(self, v):
        return self.dc / np.asarray(v, float)

    def mu_ss(self, v):
        """Regularised steady state: a asinh(exp(mu_ss_log / a) / 2)."""
        return self.mu(v, self.theta_ss(v))

    def mu_ss_log(self, v):
        return self.mu0 + (self.a - self.b) * np.log(np.asarray(v, float) / self.v0)

    def tau(self, v):
        """Relaxation time of theta at constant slip speed v [s]."""
        return self.tc + self.dc / np.asarray(v, float)

    def theta_at(self, t, v, theta0):
        """theta after time t at constant slip speed v > 0, from theta0."""
        tss = self.theta_ss(v)
        return tss + (theta0 - tss) * np.exp(-np.asarray(t, float) / self.tau(v))

    def theta_from_mu(self, mu, v):
        """Invert the regularised law: the state that gives friction mu at slip speed v."""
        psi = self.a * np.log(2 * self.v0 / np.asarray(v, float) * np.sinh(np.asarray(mu, float) / self.a))
        return self.dc / self.v0 * np.exp((psi - self.mu0) / self.b)
