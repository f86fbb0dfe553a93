"""Offline training of the grasp detectors: grasp labels from the piles' geometry (``labels``),
their target maps (``targets``), the dataset shards (``dataset``), the training loop and its
evaluation (``training``) and checkpoint averaging (``averaging``). The pick loop needs none of
it, except the oracle detector and the judge, which draw on the labels."""
