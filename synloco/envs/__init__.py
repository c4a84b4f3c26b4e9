"""The Go1 model (``go1_model``), the shared task logic (``task``), physics backends
(``backends``), the batched TorchRL env (``batched.Go1Env``) and the dm-control task
(``dm_task``)."""
