<?xml version="1.0"?>
<!-- Thrust applied directly along the engine axis (no propeller/nozzle model). -->
<direct name="direct">
</direct>
