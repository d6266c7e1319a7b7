"""The example controller's law, free of ROS: the speed ratio and the track speeds."""


def speed_ratio(e: float, alpha: float, nominal: float, k_e: float, k_alpha: float,
                limit: float) -> float:
    """i = i0 - k_e e - k_alpha alpha, the correction limited to +-limit (e > 0: left of
    the path, so the right track slows)."""
    correction = max(-limit, min(limit, -k_e * e - k_alpha * alpha))
    return nominal + correction


def track_speeds(speed: float, ratio: float) -> tuple[float, float]:
    """(V_l, V_r) = (2 V / (i + 1), 2 i V / (i + 1)), eq. 12 of the paper."""
    left = 2.0 * speed / (ratio + 1.0)
    return left, ratio * left
