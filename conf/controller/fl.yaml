# Feedback linearization with known f, tau = f(x) + Kv r (000)
_target_: nnfbctl.controllers.classical.feedback_linearization.FeedbackLinearization.create
