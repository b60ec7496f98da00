from experiments.slip import run_slip_trial


def test_push_misleads_the_encoders_not_the_gyro_modes():
    enc = run_slip_trial("encoder", seed=3, vision=False)
    kal = run_slip_trial("kalman", seed=3, vision=False)
    fus = run_slip_trial("fusion", seed=3, vision=True)
    # The push turns the robot while its wheels slip: the encoder-only robot believes
    # it is still at 0 and is left several degrees off.
    assert abs(enc.truth_heading_error_after_deg) > 5.0
    assert abs(enc.estimate_error_deg + enc.truth_heading_error_after_deg) < 0.5
    # With the gyro the robot turns back; what remains is the compass deviation (±2°).
    assert abs(fus.truth_heading_error_after_deg) < 2.5
    assert abs(kal.truth_heading_error_after_deg) < 2.5
    assert kal.gated_encoder > 50  # the Kalman filter saw the slip and dropped the encoders
    assert abs(fus.heading_error_after_deg - fus.truth_heading_error_after_deg) < 0.3
