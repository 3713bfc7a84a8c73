"""What is controlled: the plant interface (:mod:`.base`), the linear and welding models
(:mod:`.lti`, :mod:`.welding`), the MuJoCo rover (:mod:`.rover`) on its terrain
(:mod:`.terrain`), robots from MJCF, URDF or xacro (:mod:`.robot`).

A plant knows no law: nothing here imports :mod:`rcsmflc.control`.
"""
